//! The atomic writer: OUT = IN refused, nothing left behind, a stream cut short.

use super::*;

fn dir_entries(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn writer_is_atomic_and_refuses_the_input() {
    let d = temp_dir("atomic");
    let b = batch(vec![("x", f64s(&[1.0]))]);
    let out = d.join("out.arrow");
    {
        let mut w =
            IpcWriter::create(out.to_str().unwrap(), &b.schema(), Compression::None, &[]).unwrap();
        w.write(&b).unwrap();
        assert_eq!(dir_entries(&d).len(), 1, "only the temporary file exists");
        assert!(dir_entries(&d)[0].starts_with(".out.arrow.tmp-"));
        // dropped without finish
    }
    assert!(dir_entries(&d).is_empty(), "{:?}", dir_entries(&d));

    // An existing OUT stays intact until finish.
    std::fs::write(&out, b"old").unwrap();
    let mut w =
        IpcWriter::create(out.to_str().unwrap(), &b.schema(), Compression::None, &[]).unwrap();
    w.write(&b).unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), b"old");
    w.finish().unwrap();
    assert_eq!(dir_entries(&d), ["out.arrow"]);
    assert_eq!(read_all(&out).1.len(), 1);

    // OUT = IN, by the same path, another spelling, a symlink or a hard link.
    let input = out.to_str().unwrap().to_owned();
    let spelled = d.join(".").join("out.arrow");
    let link = d.join("link.arrow");
    let hard = d.join("hard.arrow");
    std::os::unix::fs::symlink(&out, &link).unwrap();
    std::fs::hard_link(&out, &hard).unwrap();
    for o in [out.clone(), spelled, link, hard] {
        let e = IpcWriter::create(
            o.to_str().unwrap(),
            &b.schema(),
            Compression::None,
            &[&input],
        )
        .unwrap_err();
        assert!(matches!(e, Error::SameFile { .. }), "{e}");
        assert!(e.to_string().contains("overwrite the input"), "{e}");
    }
    assert_eq!(read_all(&out).1.len(), 1, "input untouched");

    // An unwritable place is an I/O error naming the path.
    let e = IpcWriter::create(
        d.join("no/such/dir/o.arrow").to_str().unwrap(),
        &b.schema(),
        Compression::None,
        &[],
    )
    .unwrap_err();
    assert!(matches!(e, Error::Io { op: "create", .. }), "{e}");
}

#[test]
fn stream_cut_short_has_no_end_marker() {
    let b = batch(vec![("x", f64s(&[1.0]))]);
    #[derive(Clone, Default)]
    struct Shared(Arc<std::sync::Mutex<Vec<u8>>>);
    impl std::io::Write for Shared {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let eos = [0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0];
    let sink = Shared::default();
    let mut w =
        IpcWriter::to_writer("-", Box::new(sink.clone()), &b.schema(), Compression::None).unwrap();
    w.write(&b).unwrap();
    drop(w);
    let cut = sink.0.lock().unwrap().clone();
    assert!(!cut.ends_with(&eos));
    let sink = Shared::default();
    let mut w =
        IpcWriter::to_writer("-", Box::new(sink.clone()), &b.schema(), Compression::None).unwrap();
    w.write(&b).unwrap();
    w.finish().unwrap();
    let full = sink.0.lock().unwrap().clone();
    assert!(full.ends_with(&eos));
    assert_eq!(&full[..cut.len()], &cut[..]);
}
