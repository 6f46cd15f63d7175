//! Buckets: every order visits every bucket exactly once and covers the window.

use std::collections::HashSet;

use nodal_render::camera::{BucketOrder, PixelRect, buckets};

const ORDERS: [BucketOrder; 5] = [
    BucketOrder::Horizontal,
    BucketOrder::Vertical,
    BucketOrder::Zigzag,
    BucketOrder::Spiral,
    BucketOrder::Circle,
];

fn check_cover(window: PixelRect, tiles: &[PixelRect]) {
    let distinct: HashSet<PixelRect> = tiles.iter().copied().collect();
    assert_eq!(distinct.len(), tiles.len(), "a bucket is visited twice");
    let mut seen = vec![0u8; window.area() as usize];
    for t in tiles {
        assert!(
            !t.is_empty() && window.contains_rect(t),
            "{t:?} outside {window:?}"
        );
        for (x, y) in t.pixels() {
            seen[window.index_of(x, y).unwrap()] += 1;
        }
    }
    assert!(
        seen.iter().all(|&n| n == 1),
        "pixels not covered exactly once"
    );
}

#[test]
fn every_order_covers_every_window_once() {
    let windows = [
        PixelRect::new(0, 0, 640, 480),
        PixelRect::new(0, 0, 1, 1),
        PixelRect::new(-7, -3, 100, 33),
        PixelRect::new(5, 5, 6, 200),
        PixelRect::new(0, 0, 333, 1),
    ];
    for window in windows {
        for size in [4, 16, 32, 50] {
            for order in ORDERS {
                let tiles = buckets(window, size, order, None);
                assert_eq!(
                    tiles.len() as u32,
                    window.width().div_ceil(size) * window.height().div_ceil(size),
                    "{window:?} {size} {order:?}"
                );
                check_cover(window, &tiles);
                let prio = PixelRect::new(window.x0, window.y0 + 1, window.x0 + 40, window.y0 + 9)
                    .intersect(&window);
                let with_priority = buckets(window, size, order, Some(prio));
                check_cover(window, &with_priority);
                let first = with_priority
                    .iter()
                    .take_while(|t| t.intersects(&prio))
                    .count();
                assert_eq!(first == 0, prio.is_empty());
                assert!(with_priority[first..].iter().all(|t| !t.intersects(&prio)));
            }
        }
    }
}

#[test]
fn grid_is_anchored_at_the_window_corner() {
    let tiles = buckets(
        PixelRect::new(-5, 10, 40, 30),
        16,
        BucketOrder::Horizontal,
        None,
    );
    assert_eq!(
        tiles,
        [
            PixelRect::new(-5, 10, 11, 26),
            PixelRect::new(11, 10, 27, 26),
            PixelRect::new(27, 10, 40, 26),
            PixelRect::new(-5, 26, 11, 30),
            PixelRect::new(11, 26, 27, 30),
            PixelRect::new(27, 26, 40, 30),
        ]
    );
    assert!(buckets(PixelRect::new(0, 0, 0, 10), 16, BucketOrder::Spiral, None).is_empty());
    // Sizes are clamped, never zero.
    assert_eq!(
        buckets(PixelRect::new(0, 0, 8, 8), 0, BucketOrder::Horizontal, None).len(),
        4
    );
}

/// (column, row) of each bucket of a grid of `size`-pixel buckets at the origin.
fn cells(tiles: &[PixelRect], size: i32) -> Vec<(i32, i32)> {
    tiles.iter().map(|t| (t.x0 / size, t.y0 / size)).collect()
}

#[test]
fn simple_orders() {
    let w = PixelRect::new(0, 0, 30, 20);
    assert_eq!(
        cells(&buckets(w, 10, BucketOrder::Horizontal, None), 10),
        [(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)]
    );
    assert_eq!(
        cells(&buckets(w, 10, BucketOrder::Vertical, None), 10),
        [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)]
    );
    assert_eq!(
        cells(&buckets(w, 10, BucketOrder::Zigzag, None), 10),
        [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (0, 1)]
    );
}

#[test]
fn spiral_turns_clockwise_from_the_centre() {
    let c = cells(
        &buckets(PixelRect::new(0, 0, 50, 50), 10, BucketOrder::Spiral, None),
        10,
    );
    // Centre, right, down, left, left, up, up, right, right (y grows downwards).
    assert_eq!(
        &c[..9],
        [
            (2, 2),
            (3, 2),
            (3, 3),
            (2, 3),
            (1, 3),
            (1, 2),
            (1, 1),
            (2, 1),
            (3, 1)
        ]
    );
    for pair in c.windows(2) {
        let d = (pair[0].0 - pair[1].0).abs() + (pair[0].1 - pair[1].1).abs();
        assert_eq!(d, 1, "a full square spiral moves one bucket at a time");
    }
    // Rings grow outwards: the first 9 make the 3×3 block around the centre.
    assert!(
        c[..9]
            .iter()
            .all(|&(x, y)| (1..=3).contains(&x) && (1..=3).contains(&y))
    );
    // On a wide grid the arms leave the grid and come back; nothing is lost.
    let wide = cells(
        &buckets(PixelRect::new(0, 0, 90, 10), 10, BucketOrder::Spiral, None),
        10,
    );
    assert_eq!(wide[0], (4, 0));
    let mut sorted = wide.clone();
    sorted.sort();
    assert_eq!(sorted, (0..9).map(|i| (i, 0)).collect::<Vec<_>>());
}

#[test]
fn circle_goes_outwards() {
    let w = PixelRect::new(0, 0, 130, 70);
    let tiles = buckets(w, 10, BucketOrder::Circle, None);
    let d2 = |t: &PixelRect| {
        let cx = (t.x0 + t.x1) as f64 / 2.0 - 65.0;
        let cy = (t.y0 + t.y1) as f64 / 2.0 - 35.0;
        cx * cx + cy * cy
    };
    assert_eq!(tiles[0], PixelRect::new(60, 30, 70, 40));
    for pair in tiles.windows(2) {
        assert!(d2(&pair[0]) <= d2(&pair[1]));
    }
}

#[test]
fn order_names() {
    for o in ORDERS {
        assert_eq!(BucketOrder::parse(o.name()), Some(o));
        assert_eq!(BucketOrder::decode(Some(o.name())), (o, None));
    }
    let (o, w) = BucketOrder::decode(Some("random"));
    assert_eq!(
        (o, w.unwrap().attribute),
        (BucketOrder::Horizontal, "bucketorder")
    );
    assert_eq!(BucketOrder::decode(None), (BucketOrder::Horizontal, None));
}
