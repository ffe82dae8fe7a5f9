//! Where the time of LAS → LAS goes (`#[ignore]`: a measurement, not a check): the las crate's
//! raw-record copy, rigid's reader (records decoded into columns), and rigid's writer (columns
//! encoded into records, then the file's fsync and rename), each the median of 5 runs over the
//! same file. Run with
//! `cargo test -p rigid-arrow --test las -- --ignored las_stages --nocapture`
//! (`RIGID_LAS_TIMING_POINTS` points, 2 M by default).

use std::time::{Duration, Instant};

use arrow_array::RecordBatch;
use rigid_arrow::{Reader, WriteOptions, Writer};

use super::util::*;

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn time(runs: usize, mut f: impl FnMut()) -> Duration {
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed()
            })
            .collect(),
    )
}

#[test]
#[ignore = "a measurement: run with --ignored las_stages --nocapture"]
fn las_stages() {
    let n: usize = std::env::var("RIGID_LAS_TIMING_POINTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2_000_000);
    let t = Tmp::new();
    let input = t.path("in.las");
    // Point format 3 (GPS time and colours), in batches of 64 Ki points.
    let c = cloud(n, 1000.0);
    let c = c
        .project(&(0..c.num_columns() - 1).collect::<Vec<_>>())
        .unwrap();
    let batches: Vec<RecordBatch> = (0..n)
        .step_by(65536)
        .map(|i| c.slice(i, 65536.min(n - i)))
        .collect();
    write(&input, &batches).unwrap();
    drop(c);
    let (schema, batches, _) = read_all(&input);
    let out = t.path("out.las");

    let raw = time(5, || {
        let mut r = las::Reader::from_path(&input).unwrap();
        let header = r.header().clone();
        let mut w = las::Writer::from_path(&out, header).unwrap();
        let mut data = las::PointDataBuilder::new().for_header(r.header()).build();
        while r.fill_points(65536, &mut data).unwrap() > 0 {
            w.write_points(&data).unwrap();
        }
        w.close().unwrap();
    });
    let read = time(5, || {
        let mut r = Reader::open(&input).unwrap();
        let mut rows = 0;
        while let Some(b) = r.next_batch().unwrap() {
            rows += b.batch.num_rows();
        }
        assert_eq!(rows, n);
    });
    let mut finishing = Vec::new();
    let write = time(5, || {
        let mut w = Writer::create(&out, &schema, &WriteOptions::default()).unwrap();
        for b in &batches {
            w.write(b).unwrap();
        }
        let t = Instant::now();
        w.finish().unwrap();
        finishing.push(t.elapsed());
    });
    let finish = median(finishing);
    let ns = |d: Duration| d.as_secs_f64() * 1e9 / n as f64;
    eprintln!(
        "LAS format 3, {n} points, medians of 5: raw-record copy {:.3} s ({:.1} ns/point), \
         rigid read {:.3} s ({:.1} ns/point), rigid write {:.3} s ({:.1} ns/point; its finish, the fsync and rename, {:.3} s)",
        raw.as_secs_f64(),
        ns(raw),
        read.as_secs_f64(),
        ns(read),
        write.as_secs_f64(),
        ns(write),
        finish.as_secs_f64()
    );
}
