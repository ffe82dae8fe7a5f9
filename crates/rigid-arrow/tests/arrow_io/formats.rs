//! Format detection, stream input and output, compressed input.

use super::*;

#[test]
fn format_detection_and_stream_io() {
    assert_eq!(detect_format(b"ARROW1\0\0"), Some(InputFormat::File));
    assert_eq!(
        detect_format(&[0xFF, 0xFF, 0xFF, 0xFF, 0x10, 0, 0, 0]),
        Some(InputFormat::Stream)
    );
    assert_eq!(detect_format(&[0x10, 0, 0, 0]), Some(InputFormat::Stream));
    assert_eq!(detect_format(b"PAR1"), None);
    assert_eq!(detect_format(b""), None);
    assert_eq!(detect_format(&[0, 0, 0, 0]), None);

    let d = temp_dir("fmt");
    let b = batch(vec![
        ("x", f64s(&[1.0])),
        ("y", f64s(&[2.0])),
        ("z", f64s(&[3.0])),
    ]);
    let ps = d.join("s.arrows");
    let pf = d.join("f.arrow");
    write_file(&ps, &[b.clone(), b.clone()], Compression::None);
    write_file(&pf, &[b.clone(), b.clone()], Compression::None);
    assert_eq!(&std::fs::read(&pf).unwrap()[..6], b"ARROW1");
    assert_eq!(&std::fs::read(&ps).unwrap()[..4], &[0xFF; 4]);
    for (p, f) in [(&ps, InputFormat::Stream), (&pf, InputFormat::File)] {
        let r = IpcReader::open(p.to_str().unwrap()).unwrap();
        assert_eq!(r.format(), f);
        assert_eq!(r.map(|b| b.unwrap().batch.num_rows()).sum::<usize>(), 2);
        // The same bytes through a pipe-like reader.
        let bytes = std::fs::read(p).unwrap();
        let r = IpcReader::from_reader("-", Box::new(std::io::Cursor::new(bytes))).unwrap();
        assert_eq!(r.format(), f);
        let rows: Vec<u64> = r.map(|b| b.unwrap().first_row).collect();
        assert_eq!(rows, [0, 1]);
    }
    let junk = d.join("junk.arrow");
    std::fs::write(&junk, b"PAR1 not arrow").unwrap();
    let e = IpcReader::open(junk.to_str().unwrap()).unwrap_err();
    assert!(e.to_string().contains("not an Arrow IPC"), "{e}");
    std::fs::write(&junk, b"").unwrap();
    let e = IpcReader::open(junk.to_str().unwrap()).unwrap_err();
    assert!(e.to_string().contains("empty"), "{e}");
    let e = IpcReader::open(d.join("nope.arrow").to_str().unwrap()).unwrap_err();
    assert!(matches!(e, Error::Io { op: "open", .. }), "{e}");
}

#[test]
fn compressed_input_is_read() {
    let d = temp_dir("comp");
    let xs: Vec<f32> = (0..1000).map(|i| (i % 10) as f32).collect();
    let b = batch(vec![("x", f32s(&xs)), ("y", f32s(&xs)), ("z", f32s(&xs))]);
    for (c, name) in [
        (Compression::Lz4, "lz4.arrow"),
        (Compression::Zstd, "zstd.arrows"),
        (Compression::None, "none.arrow"),
    ] {
        let p = d.join(name);
        write_file(&p, &[b.clone(), b.clone()], c);
        let (schema, batches) = read_all(&p);
        let rc = find_role(&schema, name, Role::Points, &opts()).unwrap();
        let mut scratch = FloatBufs::new();
        let v = as_f32(
            rc.read(
                &batches[1].batch,
                batches[1].first_row,
                NullPolicy::Error,
                &mut scratch,
            )
            .unwrap(),
        );
        assert_eq!(v[2], xs, "{name}");
    }
    let size = |n: &str| std::fs::metadata(d.join(n)).unwrap().len();
    assert!(size("lz4.arrow") < size("none.arrow"));
    assert_eq!(Compression::parse("zstd"), Some(Compression::Zstd));
    assert_eq!(Compression::parse("gzip"), Some(Compression::Gzip));
    assert_eq!(Compression::parse("brotli"), None);
}
