//! The PNG line chart: a file a PNG decoder reads back, of the promised size, with the series'
//! colours and text on it.

use std::fs::File;
use std::io::BufReader;

use slosh::output::plot::{line_chart, Series};

fn decode(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(BufReader::new(File::open(path).expect("png exists")));
    let mut reader = decoder.read_info().expect("a valid PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
    let info = reader.next_frame(&mut buf).expect("a decodable frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn line_chart_writes_a_decodable_png_with_every_series() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub/chart.png");
    let sine: Vec<(f64, f64)> =
        (0..400).map(|k| (k as f64 * 0.05, 0.01 * (k as f64 * 0.3).sin())).collect();
    let cosine: Vec<(f64, f64)> =
        (0..400).map(|k| (k as f64 * 0.05, 0.005 * (k as f64 * 0.3).cos())).collect();
    let series = [
        Series { label: "uncontrolled", points: &sine },
        Series { label: "expert", points: &cosine },
    ];
    line_chart(&path, "eta_l at the left gauge", "t (s)", "eta_l - d (m)", &series).unwrap();
    let (w, h, rgb) = decode(&path);
    assert_eq!((w, h), (1000, 600));
    let count = |c: [u8; 3]| rgb.chunks(3).filter(|p| *p == c).count();
    // The first two palette colours (the curves) and black (frame and text) are drawn; most of
    // the image is white background.
    assert!(count([31, 119, 180]) > 500, "first series drawn");
    assert!(count([214, 39, 40]) > 500, "second series drawn");
    assert!(count([0, 0, 0]) > 2000, "frame and text drawn");
    assert!(count([255, 255, 255]) > (w * h / 2) as usize);
}

#[test]
fn line_chart_survives_empty_flat_and_non_finite_series() {
    let dir = tempfile::tempdir().unwrap();
    let flat = [(0.0, 1.0), (1.0, 1.0), (f64::NAN, 2.0), (2.0, f64::INFINITY)];
    let series = [Series { label: "flat", points: &flat }, Series { label: "empty", points: &[] }];
    let path = dir.path().join("flat.png");
    line_chart(&path, "flat", "x", "y", &series).unwrap();
    assert_eq!(decode(&path).0, 1000);
    let none = dir.path().join("none.png");
    line_chart(&none, "nothing", "x", "y", &[]).unwrap();
    assert_eq!(decode(&none).1, 600);
}

#[test]
fn line_chart_names_the_file_it_cannot_write() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, b"x").unwrap();
    let path = blocker.join("chart.png");
    let err = line_chart(&path, "t", "x", "y", &[]).unwrap_err();
    assert!(format!("{err:#}").contains("chart.png"), "{err:#}");
}
