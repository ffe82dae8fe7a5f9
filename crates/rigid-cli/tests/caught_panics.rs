//! A panic that rigid catches on purpose stays silent: a LAZ whose compressed points trip an
//! assertion inside the laz crate (caught by the LAS reader and turned into a data error) ends
//! in one error line naming the file, exit 1, no "internal error", and no file left behind.

mod common;

use common::*;

#[test]
fn a_corrupt_laz_is_a_data_error_not_an_internal_one() {
    let t = Tmp::new();
    let seed = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fuzz/seeds/las_reader/fmt0.laz"
    );
    let mut bytes = std::fs::read(seed).unwrap();
    // This byte of the LASzip VLR makes laz's parallel decompressor assert.
    bytes[109] ^= 0xA5;
    let input = t.path("bad.laz");
    std::fs::write(&input, &bytes).unwrap();
    for args in [
        vec!["inspect", input.as_str()],
        vec!["transform", input.as_str(), "", "--pose", "1,2,3,1,0,0,0"],
    ] {
        let out = t.path("out.laz");
        let args: Vec<&str> = args
            .iter()
            .map(|a| if a.is_empty() { out.as_str() } else { *a })
            .collect();
        let o = rigid(&args);
        fails(&o, 1, &[&input, "corrupt point data"]);
        assert!(!stderr(&o).contains("internal error"), "{}", stderr(&o));
        assert_eq!(t.files(), ["bad.laz"], "{args:?} left a file behind");
    }
}
