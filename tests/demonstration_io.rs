//! Loading demonstrations and preparing them for learning: formats, column selection, DTW,
//! resampling, spline velocities, and errors that name the file, row and column.

use clamp::demonstration::{
    self, Alignment, Demonstration, DemonstrationError, LoadSettings, PrepareSettings,
};
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-demo-io-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn load_err(path: &Path, settings: &LoadSettings) -> String {
    demonstration::load(path, settings).unwrap_err().to_string()
}

#[test]
fn box_closing_loads_with_positions_and_velocities_by_name() {
    let demos =
        demonstration::load(Path::new("data/box_closing"), &LoadSettings::default()).unwrap();
    assert_eq!(demos.len(), 6);
    assert!(demos[0].name.ends_with("demo_01.csv") && demos[5].name.ends_with("demo_06.csv"));
    for d in &demos {
        assert_eq!((d.dims(), d.num_samples()), (3, 250));
        let v = d.velocities.as_ref().unwrap();
        assert!(v.iter().all(|x| x.is_finite() && x.abs() < 1.0));
    }
    assert_eq!(demos[0].positions[(1, 0)], -0.4327960026);
    assert_eq!(
        demos[0].velocities.as_ref().unwrap()[(2, 0)],
        0.0004030497486
    );
    assert_eq!(demos[0].times[249], 39.12);
}

#[test]
fn columns_can_be_picked_by_name_and_dt_overrides_times() {
    let dir = scratch("columns");
    let f = write(
        &dir,
        "a.csv",
        "time,q1,q2,extra\n0,1,2,9\n0.5,1.5,2.5,9\n1.1,2,3,9\n",
    );
    let s = LoadSettings {
        time_column: "time".into(),
        position_columns: Some(vec!["q2".into(), "q1".into()]),
        ..LoadSettings::default()
    };
    let d = &demonstration::load(&f, &s).unwrap()[0];
    assert_eq!(
        d.positions,
        DMatrix::from_row_slice(2, 3, &[2.0, 2.5, 3.0, 1.0, 1.5, 2.0])
    );
    assert_eq!(d.times, vec![0.0, 0.5, 1.1]);
    assert!(d.velocities.is_none());
    let s = LoadSettings {
        delta_t: Some(0.25),
        ..s
    };
    assert_eq!(
        demonstration::load(&f, &s).unwrap()[0].times,
        vec![0.0, 0.25, 0.5]
    );
    // Without --pos-columns every column but time is a position.
    let s = LoadSettings {
        time_column: "time".into(),
        ..LoadSettings::default()
    };
    assert_eq!(demonstration::load(&f, &s).unwrap()[0].dims(), 3);
    let s = LoadSettings {
        time_column: "time".into(),
        position_columns: Some(vec!["q1".into()]),
        velocity_columns: Some(vec!["extra".into()]),
        ..LoadSettings::default()
    };
    let d = &demonstration::load(&f, &s).unwrap()[0];
    assert_eq!(d.velocities.as_ref().unwrap()[(0, 2)], 9.0);
}

#[test]
fn json_and_npy_inputs_load() {
    let dir = scratch("formats");
    let j = write(
        &dir,
        "d.json",
        r#"{"dt": 0.1, "demos": [
            {"pos": [[0, 0], [1, 1], [2, 4]]},
            {"t": [0, 0.2, 0.3], "pos": [[0, 1], [1, 2], [2, 3]], "vel": [[1, 1], [1, 1], [1, 1]]}]}"#,
    );
    let demos = demonstration::load(&j, &LoadSettings::default()).unwrap();
    assert_eq!(demos.len(), 2);
    assert_eq!(demos[0].times, vec![0.0, 0.1, 0.2]);
    assert_eq!(demos[1].times, vec![0.0, 0.2, 0.3]);
    assert_eq!(demos[0].positions[(1, 2)], 4.0);
    assert!(demos[1].velocities.is_some());

    // An M × T × D little-endian float64 array in C order, written by hand.
    let (m, t, d) = (2usize, 4usize, 2usize);
    let header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({m}, {t}, {d}), }}");
    let mut h = header.into_bytes();
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(b' ');
    }
    h.push(b'\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((h.len() as u16).to_le_bytes());
    bytes.extend(&h);
    for demo in 0..m {
        for j in 0..t {
            for c in 0..d {
                bytes.extend((100.0 * demo as f64 + 10.0 * j as f64 + c as f64).to_le_bytes());
            }
        }
    }
    let npy = dir.join("d.npy");
    std::fs::write(&npy, &bytes).unwrap();
    let err = load_err(&npy, &LoadSettings::default());
    assert!(err.contains("--dt"), "{err}");
    let demos = demonstration::load(
        &npy,
        &LoadSettings {
            delta_t: Some(0.5),
            ..LoadSettings::default()
        },
    )
    .unwrap();
    assert_eq!(demos.len(), 2);
    assert_eq!(demos[1].positions[(1, 3)], 131.0);
    assert_eq!(demos[1].times[3], 1.5);
    // A NaN in the array is located.
    let at = bytes.len() - 8 * 3;
    bytes[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    std::fs::write(&npy, &bytes).unwrap();
    let err = load_err(
        &npy,
        &LoadSettings {
            delta_t: Some(0.5),
            ..LoadSettings::default()
        },
    );
    assert!(
        err.contains("d.npy") && err.contains("demo 1, row 2, column 1"),
        "{err}"
    );
}

#[test]
fn malformed_csv_errors_name_the_file_line_and_column() {
    let dir = scratch("malformed");
    let s = LoadSettings::default();
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "nan.csv",
            "t,px,py\n0,1,2\n0.1,nan,2\n",
            &["nan.csv", "line 3", "\"px\"", "not finite"],
        ),
        (
            "text.csv",
            "t,px,py\n0,1,2\n0.1,1,abc\n",
            &["text.csv", "line 3", "\"py\"", "not a number"],
        ),
        (
            "ragged.csv",
            "t,px,py\n0,1,2\n0.1,1\n",
            &["ragged.csv", "line 3", "2 fields", "header has 3"],
        ),
        (
            "time.csv",
            "t,px\n0,1\n# a comment line\n0.2,2\n0.1,3\n",
            &["time.csv", "line 5", "does not increase"],
        ),
        ("short.csv", "t,px\n0,1\n", &["short.csv", "1 sample"]),
        ("nohead.csv", "0,1,2\n0.1,1,2\n", &["nohead.csv", "header"]),
        (
            "notime.csv",
            "x,y\n0,1\n1,2\n",
            &["notime.csv", "no column \"t\"", "--dt"],
        ),
        ("empty.csv", "", &["empty.csv"]),
    ];
    for (name, text, wanted) in cases {
        let f = write(&dir, name, text);
        let err = load_err(&f, &s);
        for w in *wanted {
            assert!(err.contains(w), "{name}: {err:?} lacks {w:?}");
        }
    }
    let f = write(&dir, "ok.csv", "t,px,py\n0,1,2\n0.1,1,2\n");
    let err = load_err(
        &f,
        &LoadSettings {
            position_columns: Some(vec!["px".into(), "pq".into()]),
            ..s.clone()
        },
    );
    assert!(
        err.contains("ok.csv") && err.contains("no column \"pq\"") && err.contains("t,px,py"),
        "{err}"
    );
    let err = load_err(
        &f,
        &LoadSettings {
            time_column: "time".into(),
            ..s.clone()
        },
    );
    assert!(err.contains("no column \"time\""), "{err}");
    let err = load_err(&dir.join("missing.csv"), &s);
    assert!(err.contains("missing.csv"), "{err}");
    let empty = dir.join("nothing");
    std::fs::create_dir_all(&empty).unwrap();
    write(&empty, "notes.txt", "not a csv");
    let err = load_err(&empty, &s);
    assert!(err.contains("nothing") && err.contains("no .csv"), "{err}");
    let j = write(
        &dir,
        "bad.json",
        r#"{"demos": [{"t": [0, 1], "pos": [[0, 0], [1]]}]}"#,
    );
    let err = load_err(&j, &s);
    assert!(
        err.contains("bad.json") && err.contains("demos[0].pos row 1"),
        "{err}"
    );
    let j = write(
        &dir,
        "syntax.json",
        "{\"demos\": [\n  {\"pos\": [[0, NaN]]}]}",
    );
    let err = load_err(&j, &s);
    assert!(
        err.contains("syntax.json") && err.contains("line 2"),
        "{err}"
    );
}

fn demo(name: &str, times: Vec<f64>, f: impl Fn(f64) -> [f64; 2]) -> Demonstration {
    let positions = DMatrix::from_fn(2, times.len(), |r, c| f(times[c])[r]);
    Demonstration::new(name, times, positions, None).unwrap()
}

#[test]
fn one_demo_and_mismatched_dimensions_are_rejected_by_prepare() {
    let a = demo("a", vec![0.0, 1.0, 2.0], |t| [t, 2.0 * t]);
    let err =
        demonstration::prepare(std::slice::from_ref(&a), &PrepareSettings::default()).unwrap_err();
    assert!(matches!(err, DemonstrationError::TooFewDemos { count: 1 }));
    let err = demonstration::prepare(
        &[a.clone(), a.clone(), a.clone()],
        &PrepareSettings::default(),
    )
    .unwrap_err();
    assert!(
        matches!(err, DemonstrationError::IdenticalDemos { count: 3, .. }),
        "{err}"
    );
    let b = Demonstration::new("b.csv", vec![0.0, 1.0, 2.0], DMatrix::zeros(3, 3), None).unwrap();
    let err = demonstration::prepare(&[a.clone(), b], &PrepareSettings::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("b.csv has 3 position dimension(s)") && err.contains("a has 2"),
        "{err}"
    );
    let err = demonstration::prepare(
        &[a.clone(), a.clone()],
        &PrepareSettings {
            reference: Some(5),
            ..PrepareSettings::default()
        },
    );
    assert!(err.is_err());
    assert!(Demonstration::new("c", vec![0.0, 0.0], DMatrix::zeros(1, 2), None).is_err());
    assert!(Demonstration::new(
        "c",
        vec![0.0, 1.0],
        DMatrix::from_element(1, 2, f64::NAN),
        None
    )
    .is_err());
}

fn reference_curve(t: f64) -> [f64; 2] {
    // A smooth path with distinct features along it, so the warp is identifiable.
    [
        0.3 * t + 0.2 * (2.0 * t).sin(),
        0.5 * (1.3 * t).cos() + 0.1 * t * t,
    ]
}

#[test]
fn dtw_aligns_time_warped_copies_of_a_demo_onto_it() {
    let duration = 4.0;
    let n_ref = 200;
    let times = |n: usize, span: f64| {
        (0..n)
            .map(|j| span * j as f64 / (n - 1) as f64)
            .collect::<Vec<f64>>()
    };
    let reference = demo("ref", times(n_ref, duration), reference_curve);
    // Warped copies q(s) = ref(g(s)) with monotone g, other lengths and durations.
    // (samples, duration, g)
    type Warp = (usize, f64, Box<dyn Fn(f64) -> f64>);
    let warps: Vec<Warp> = vec![
        (150, 3.0, Box::new(|u: f64| u.powf(1.6))),
        (
            260,
            5.0,
            Box::new(|u: f64| u + 0.15 * (2.0 * std::f64::consts::PI * u).sin()),
        ),
        (180, 4.0, Box::new(|u: f64| 1.0 - (1.0 - u).powf(1.4))),
    ];
    let mut demos = vec![reference.clone()];
    for (j, (n, span, g)) in warps.iter().enumerate() {
        demos.push(demo(&format!("warp{j}"), times(*n, *span), |s| {
            reference_curve(duration * g(s / span))
        }));
    }
    let settings = PrepareSettings {
        reference: Some(0),
        ..PrepareSettings::default()
    };
    let aligned = demonstration::prepare(&demos, &settings).unwrap();
    assert_eq!(aligned.num_states(), n_ref);
    assert!((aligned.delta_t() - duration / (n_ref - 1) as f64).abs() < 1e-12);
    let unaligned = demonstration::prepare(
        &demos,
        &PrepareSettings {
            alignment: Alignment::None,
            ..settings.clone()
        },
    )
    .unwrap();
    let step = (1..n_ref)
        .map(|j| (reference.positions.column(j) - reference.positions.column(j - 1)).norm())
        .fold(0.0, f64::max);
    let ref_states = aligned.demo(0);
    for m in 1..demos.len() {
        let err = |set: &demonstration::TrainingSet| {
            (0..n_ref)
                .map(|i| {
                    (set.demo(m).fixed_rows::<2>(0).column(i)
                        - ref_states.fixed_rows::<2>(0).column(i))
                    .norm()
                })
                .fold(0.0, f64::max)
        };
        let (e_dtw, e_none) = (err(&aligned), err(&unaligned));
        // Within a couple of reference sample steps, and far better than not aligning.
        assert!(
            e_dtw < 2.0 * step,
            "warp {m}: aligned error {e_dtw:.4} vs sample step {step:.4}"
        );
        assert!(
            e_dtw < 0.1 * e_none,
            "warp {m}: aligned {e_dtw:.4}, unaligned {e_none:.4}"
        );
        // Velocities are on the reference's clock.
        let v_err = (0..n_ref)
            .skip(5)
            .take(n_ref - 10)
            .map(|i| (aligned.demo(m)[(2, i)] - ref_states[(2, i)]).abs())
            .sum::<f64>()
            / (n_ref - 10) as f64;
        assert!(v_err < 0.05, "warp {m}: mean velocity error {v_err}");
    }
}

#[test]
fn spline_velocities_of_a_cubic_are_exact_through_prepare() {
    let cubic = |t: f64| {
        [
            1.0 + 0.5 * t - 0.2 * t * t + 0.05 * t * t * t,
            -0.3 * t * t * t + t,
        ]
    };
    let d_cubic = |t: f64| [0.5 - 0.4 * t + 0.15 * t * t, -0.9 * t * t + 1.0];
    let uneven: Vec<f64> = (0..25)
        .map(|j| j as f64 * 0.1 + 0.03 * (j % 3) as f64)
        .collect();
    let a = demo("a", uneven.clone(), cubic);
    // A second, shifted recording (identical copies are refused): the first is checked.
    let b = demo("b", uneven, |t| cubic(t).map(|x| x + 0.1));
    // Resampled onto 40 states over the same span without warping.
    let set = demonstration::prepare(
        &[a, b],
        &PrepareSettings {
            alignment: Alignment::None,
            num_states: Some(40),
            ..PrepareSettings::default()
        },
    )
    .unwrap();
    let t0 = 0.0;
    for i in 0..40 {
        let t = t0 + i as f64 * set.delta_t();
        let (p, v) = (cubic(t), d_cubic(t));
        for c in 0..2 {
            assert!((set.demo(0)[(c, i)] - p[c]).abs() < 1e-12);
            assert!(
                (set.demo(0)[(2 + c, i)] - v[c]).abs() < 1e-10,
                "state {i}: {} vs {}",
                set.demo(0)[(2 + c, i)],
                v[c]
            );
        }
    }
}

#[test]
fn recorded_velocities_are_kept_and_scaled_with_the_time_span() {
    let times: Vec<f64> = (0..5).map(|j| j as f64).collect();
    let pos = DMatrix::from_fn(1, 5, |_, c| c as f64);
    let vel = DMatrix::from_element(1, 5, 1.0);
    let a = Demonstration::new("a", times.clone(), pos.clone(), Some(vel.clone())).unwrap();
    let slow_times: Vec<f64> = times.iter().map(|t| 2.0 * t).collect();
    let b = Demonstration::new("b", slow_times, pos, Some(vel * 0.5)).unwrap();
    let set = demonstration::prepare(
        &[a, b],
        &PrepareSettings {
            alignment: Alignment::None,
            reference: Some(0),
            ..PrepareSettings::default()
        },
    )
    .unwrap();
    assert_eq!(set.demo(0), set.demo(1));
    assert_eq!(set.demo(1)[(1, 3)], 1.0);
}
