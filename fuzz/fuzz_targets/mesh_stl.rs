#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| clamp_fuzz::mesh_stl(data));
