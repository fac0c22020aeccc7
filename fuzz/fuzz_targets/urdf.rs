#![no_main]
// urdf_from_str contains panics of urdf-rs's XML layer (catch_unwind, see src/robot/urdf.rs).
// libfuzzer-sys's panic hook would abort on those before they are caught, so this target puts
// the default hook back; a panic that escapes the library still aborts in libfuzzer-sys's own
// catch_unwind and is reported as a crash.
libfuzzer_sys::fuzz_target!(
    init: drop(std::panic::take_hook()),
    |data: &[u8]| clamp_fuzz::urdf(data)
);
