use super::*;

fn meta(mode: MapMode, negate: bool) -> MapYaml {
    MapYaml {
        image: PathBuf::from("x.pgm"),
        resolution: 0.05,
        origin: [0.0; 3],
        negate,
        occupied_thresh: 0.65,
        free_thresh: 0.196,
        mode,
    }
}

#[test]
fn yaml_subset_reads_map_server_files() {
    let f = Path::new("/maps/m.yaml");
    let text = "image: map.pgm  # the image\nresolution: 0.050000\norigin: [-15.0, -15.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    let m = parse_yaml(text, f).unwrap();
    assert_eq!(m.image, PathBuf::from("/maps/map.pgm"));
    assert_eq!(m.origin, [-15.0, -15.0, 0.0]);
    assert_eq!(m.mode, MapMode::Trinary);
    assert!(!m.negate);
    let block = "---\nimage: '/abs/m.png'\nresolution: 1\norigin:\n  - 1\n  - 2\n  - 0\nnegate: true\noccupied_thresh: 0.6\nfree_thresh: 0.1\nmode: scale\n";
    let m = parse_yaml(block, f).unwrap();
    assert_eq!(m.image, PathBuf::from("/abs/m.png"));
    assert_eq!(m.origin, [1.0, 2.0, 0.0]);
    assert!(m.negate);
    assert_eq!(m.mode, MapMode::Scale);
}

#[test]
fn yaml_errors_name_the_field() {
    let f = Path::new("m.yaml");
    let good = "image: a.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    let cases = [
        ("resolution: 0.05\n", "resolution: -1\n", "resolution"),
        ("resolution: 0.05\n", "resolution: abc\n", "resolution"),
        ("resolution: 0.05\n", "resolution: .nan\n", "resolution"),
        ("origin: [0, 0, 0]\n", "origin: [0, 0]\n", "origin"),
        ("origin: [0, 0, 0]\n", "origin: [0, x, 0]\n", "origin[1]"),
        ("free_thresh: 0.196\n", "free_thresh: 0.7\n", "free_thresh"),
        ("free_thresh: 0.196\n", "free_thresh: -0.1\n", "free_thresh"),
        (
            "occupied_thresh: 0.65\n",
            "occupied_thresh: 1.5\n",
            "occupied_thresh",
        ),
        ("negate: 0\n", "negate: maybe\n", "negate"),
        ("negate: 0\n", "", "negate"),
        (
            "image: a.pgm\n",
            "image: !!python/object:os.system x\n",
            "image",
        ),
        ("image: a.pgm\n", "image: &a x\n", "image"),
        ("image: a.pgm\n", "image: a.pgm\nimage: b.pgm\n", "image"),
    ];
    for (from, to, field) in cases {
        let text = good.replace(from, to);
        match parse_yaml(&text, f) {
            Err(Error::InvalidFile {
                field: got, file, ..
            }) => {
                assert_eq!(got, field, "{to:?}");
                assert_eq!(file, "m.yaml");
            }
            other => panic!("{to:?}: {other:?}"),
        }
    }
    let mode = format!("{good}mode: fancy\n");
    assert!(
        matches!(parse_yaml(&mode, f), Err(Error::InvalidFile { field, .. }) if field == "mode")
    );
}

fn gray(values: &[u16], maxval: u32, alpha: Option<&[u16]>) -> Image {
    let mut samples = Vec::new();
    for (i, &v) in values.iter().enumerate() {
        samples.push(v);
        if let Some(a) = alpha {
            samples.push(a[i]);
        }
    }
    Image {
        width: values.len(),
        height: 1,
        channels: if alpha.is_some() { 2 } else { 1 },
        maxval,
        samples,
    }
}

#[test]
fn trinary_thresholds_and_negate() {
    // occ = 1 - v/255: 254 -> 0.0039 free; 0 -> 1 occupied; 205 -> 0.196 unknown (not <);
    // 206 -> 0.1922 free; 89 -> 0.6510 occupied; 90 -> 0.647 unknown.
    let img = gray(&[254, 0, 205, 206, 89, 90], 255, None);
    assert_eq!(
        occupancy(&img, &meta(MapMode::Trinary, false)),
        vec![0, 100, -1, 0, 100, -1]
    );
    // negate: occ = v/255.
    assert_eq!(
        occupancy(&img, &meta(MapMode::Trinary, true)),
        vec![100, 0, 100, 100, -1, -1]
    );
}

#[test]
fn alpha_counts_in_trinary_and_makes_scale_unknown() {
    // Gray 255 with alpha 0: shade = (3 * 255 + 0) / 4 / 255 = 0.75, occ = 0.25: unknown.
    let img = gray(&[255, 255], 255, Some(&[0, 255]));
    assert_eq!(occupancy(&img, &meta(MapMode::Trinary, false)), vec![-1, 0]);
    assert_eq!(occupancy(&img, &meta(MapMode::Scale, false)), vec![-1, 0]);
}

#[test]
fn scale_and_raw_values() {
    // Scale: occ = 1 - 128/255 = 0.498; (0.498 - 0.196) / (0.65 - 0.196) * 100 = 66.5 -> 67.
    let img = gray(&[128, 0, 255], 255, None);
    let occ: f64 = 1.0 - 128.0 / 255.0;
    let q = ((occ - 0.196) / (0.65 - 0.196) * 100.0).round_ties_even() as i8;
    assert_eq!(
        occupancy(&img, &meta(MapMode::Scale, false)),
        vec![q, 100, 0]
    );
    // Raw: round(255 * shade) if <= 100; negate ignored.
    let img = gray(&[0, 100, 101, 255], 255, None);
    assert_eq!(
        occupancy(&img, &meta(MapMode::Raw, false)),
        vec![0, 100, -1, -1]
    );
    assert_eq!(
        occupancy(&img, &meta(MapMode::Raw, true)),
        vec![0, 100, -1, -1]
    );
}

#[test]
fn rows_are_flipped() {
    let img = Image {
        width: 1,
        height: 2,
        channels: 1,
        maxval: 255,
        samples: vec![0, 255],
    };
    // Image row 0 (top) is occupied: it becomes the last row of the grid.
    assert_eq!(
        occupancy(&img, &meta(MapMode::Trinary, false)),
        vec![0, 100]
    );
}
