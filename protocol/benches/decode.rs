//! Decoding and converting SSL-Vision detection frames of a 6-camera division A field.
//!
//! Each camera's packet carries all 22 robots (11 per team) and one ball: the worst
//! case, where every camera sees the whole field. Baselines in the same group: copying
//! the bytes (the floor) and prost's decode alone (what the element-count pre-scan and the
//! conversion add to); the pre-scan alone is `prescan_1_camera`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use prost::Message;
use smallsize_protocol::wire::{
    SslDetectionBall, SslDetectionFrame, SslDetectionRobot, SslWrapperPacket,
};
use smallsize_protocol::{
    CameraMerger, MergeSettings, count_elements, decode_wrapper, merge_frames,
    vision_frame_from_wire,
};

fn camera_packet(camera_id: u32) -> Vec<u8> {
    let robot = |i: u32, sign: f32| SslDetectionRobot {
        confidence: 0.93,
        robot_id: Some(i),
        x: sign * (500.0 + 480.0 * i as f32) + camera_id as f32,
        y: -4000.0 + 700.0 * i as f32,
        orientation: Some(0.3 * i as f32 - 1.5),
        pixel_x: 100.0 + 50.0 * i as f32,
        pixel_y: 300.0 + 20.0 * i as f32,
        height: Some(150.0),
    };
    SslWrapperPacket {
        source: None,
        detection: Some(SslDetectionFrame {
            frame_number: 123_456,
            t_capture: 1_700_000_000.016 + 0.001 * f64::from(camera_id),
            t_sent: 1_700_000_000.020,
            t_capture_camera: Some(10_400_000.5),
            camera_id,
            balls: vec![SslDetectionBall {
                confidence: 0.97,
                area: Some(78),
                x: 1980.0,
                y: 40.0,
                z: None,
                pixel_x: 812.0,
                pixel_y: 402.0,
            }],
            robots_yellow: (0..11).map(|i| robot(i, 1.0)).collect(),
            robots_blue: (0..11).map(|i| robot(i, -1.0)).collect(),
        }),
        geometry: None,
    }
    .encode_to_vec()
}

/// Division A (12 × 9 m) seen by 6 cameras in a 3 × 2 grid, each covering its 4 × 4.5 m
/// cell plus 0.3 m of overlap; 22 robots spread over the field, each in every camera
/// whose view holds it.
fn grid_packets() -> Vec<Vec<u8>> {
    let robots: Vec<(u32, bool, f32, f32)> = (0..22u32)
        .map(|i| {
            (i % 11, i < 11, -5500.0 + 523.0 * i as f32, -4000.0 + (i as f32 * 1733.0) % 8000.0)
        })
        .collect();
    (0..6u32)
        .map(|camera_id| {
            let (cx, cy) = (camera_id % 3, camera_id / 3);
            let (x0, x1) =
                (-6000.0 + 4000.0 * cx as f32 - 300.0, -2000.0 + 4000.0 * cx as f32 + 300.0);
            let (y0, y1) = (-4500.0 + 4500.0 * cy as f32 - 300.0, 4500.0 * cy as f32 + 300.0);
            let seen =
                |&&(_, _, x, y): &&(u32, bool, f32, f32)| x >= x0 && x <= x1 && y >= y0 && y <= y1;
            let detection = |&(id, _, x, y): &(u32, bool, f32, f32)| SslDetectionRobot {
                confidence: 0.93,
                robot_id: Some(id),
                x,
                y,
                orientation: Some(0.1 * id as f32),
                pixel_x: 320.0,
                pixel_y: 240.0,
                height: Some(150.0),
            };
            SslWrapperPacket {
                source: None,
                detection: Some(SslDetectionFrame {
                    frame_number: 99,
                    t_capture: 1_700_000_000.016,
                    t_sent: 1_700_000_000.020,
                    t_capture_camera: None,
                    camera_id,
                    balls: Vec::new(),
                    robots_yellow: robots
                        .iter()
                        .filter(seen)
                        .filter(|r| r.1)
                        .map(detection)
                        .collect(),
                    robots_blue: robots
                        .iter()
                        .filter(seen)
                        .filter(|r| !r.1)
                        .map(detection)
                        .collect(),
                }),
                geometry: None,
            }
            .encode_to_vec()
        })
        .collect()
}

fn decode_convert_all(packets: &[Vec<u8>]) -> Vec<smallsize_protocol::VisionFrame> {
    packets
        .iter()
        .map(|p| {
            let packet = decode_wrapper(black_box(p)).unwrap();
            vision_frame_from_wire(packet.detection.as_ref().unwrap()).unwrap().frame
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let packets: Vec<Vec<u8>> = (0..6).map(camera_packet).collect();
    let one = &packets[0];
    let mut group = c.benchmark_group("division_a_detection");
    group.bench_function("baseline_copy_bytes_1_camera", |b| b.iter(|| black_box(one.clone())));
    group.bench_function("baseline_prost_decode_1_camera", |b| {
        b.iter(|| SslWrapperPacket::decode(black_box(one.as_slice())).unwrap())
    });
    group.bench_function("prescan_1_camera", |b| {
        b.iter(|| count_elements::<SslWrapperPacket>(black_box(one.as_slice())).unwrap())
    });
    group.bench_function("checked_decode_1_camera", |b| {
        b.iter(|| decode_wrapper(black_box(one)).unwrap())
    });
    group.bench_function("decode_convert_1_camera", |b| {
        b.iter(|| {
            let packet = decode_wrapper(black_box(one)).unwrap();
            vision_frame_from_wire(packet.detection.as_ref().unwrap()).unwrap().frame
        })
    });
    group.bench_function("decode_convert_6_cameras", |b| {
        b.iter(|| {
            packets
                .iter()
                .map(|p| {
                    let packet = decode_wrapper(black_box(p)).unwrap();
                    vision_frame_from_wire(packet.detection.as_ref().unwrap()).unwrap().frame
                })
                .collect::<Vec<_>>()
        })
    });
    group.bench_function("decode_convert_merge_6_cameras", |b| {
        b.iter(|| {
            let frames: Vec<_> = packets
                .iter()
                .map(|p| {
                    let packet = decode_wrapper(black_box(p)).unwrap();
                    vision_frame_from_wire(packet.detection.as_ref().unwrap()).unwrap().frame
                })
                .collect();
            let refs: Vec<_> = frames.iter().collect();
            merge_frames(&refs, 0.1)
        })
    });
    group.bench_function("merger_push_1_camera_of_6", |b| {
        let mut merger = CameraMerger::new(MergeSettings::default());
        for p in &packets {
            let packet = decode_wrapper(p).unwrap();
            merger.push(vision_frame_from_wire(packet.detection.as_ref().unwrap()).unwrap().frame);
        }
        let frame =
            vision_frame_from_wire(decode_wrapper(one).unwrap().detection.as_ref().unwrap())
                .unwrap()
                .frame;
        b.iter(|| merger.push(black_box(frame.clone())))
    });
    let grid = grid_packets();
    let seen: usize = decode_convert_all(&grid).iter().map(|f| f.robots.len()).sum();
    assert!(seen >= 22, "every robot is seen at least once ({seen})");
    group.bench_function("grid_decode_convert_merge_6_cameras", |b| {
        b.iter(|| {
            let frames = decode_convert_all(&grid);
            let refs: Vec<_> = frames.iter().collect();
            merge_frames(&refs, 0.1)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
