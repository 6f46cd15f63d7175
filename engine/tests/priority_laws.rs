//! Laws of the ranking rule, over random candidates (`resolve::merge`).

use bevy_ecs::world::World;
use nodal_engine::attributes::Attr;
use nodal_engine::resolve::{Candidate, Rank, ResolvedSet, Value, merge, rank_order};
use nodal_nsi::Arg;
use proptest::prelude::*;
use std::cmp::Ordering;
use std::sync::Arc;

fn candidate(
    e: bevy_ecs::entity::Entity,
    priority: i32,
    connection: bool,
    position: (u32, u64),
    v: i32,
) -> Candidate {
    Candidate {
        name: "visibility".into(),
        value: Value::Attr(Attr::Static(Arg::integer("visibility", &[v]))),
        from: e,
        priority,
        connection,
        position,
        receiver: None,
    }
}

/// One definition: (priority, connection, position, value).
type Def = (i32, bool, (u32, u64), i32);

/// Path levels (index = depth) of definitions.
fn levels() -> impl Strategy<Value = Vec<Vec<Def>>> {
    proptest::collection::vec(
        proptest::collection::vec(
            (-2..3i32, any::<bool>(), (0..3u32, 0..4u64), 0..100i32),
            0..4,
        ),
        1..5,
    )
}

fn resolve(world: &mut World, levels: &[Vec<Def>]) -> Arc<ResolvedSet> {
    let mut set = Arc::new(ResolvedSet::new());
    for (depth, level) in levels.iter().enumerate() {
        let cands: Vec<Candidate> = level
            .iter()
            .map(|&(p, c, pos, v)| candidate(world.spawn_empty().id(), p, c, pos, v))
            .collect();
        set = merge(&set, &cands, depth as u32);
    }
    set
}

proptest! {
    /// The winner is the maximum of every candidate under `rank_order`.
    #[test]
    fn the_winner_is_the_best_ranked(levels in levels()) {
        let mut world = World::new();
        let set = resolve(&mut world, &levels);
        let all: Vec<(Rank, i32)> = levels
            .iter()
            .enumerate()
            .flat_map(|(d, l)| l.iter().map(move |&(p, c, pos, v)| (Rank { priority: p, connection: c, specific: false, depth: d as u32, position: pos }, v)))
            .collect();
        let best = all.iter().copied().reduce(|a, b| if rank_order(&b.0, &a.0) == Ordering::Greater { b } else { a });
        let got = set.get("visibility".as_bytes()).and_then(|r| r.winner.as_ref());
        match (best, got) {
            (None, None) => {}
            (Some((rank, v)), Some(w)) => {
                prop_assert_eq!(w.rank, rank);
                prop_assert_eq!(&w.value, &Value::Attr(Attr::Static(Arg::integer("visibility", &[v]))));
            }
            (b, g) => prop_assert!(false, "expected {b:?}, got {g:?}"),
        }
    }

    /// Adding a candidate ranked strictly below the winner never changes the result.
    #[test]
    fn a_lower_candidate_changes_nothing(levels in levels(), at in 0..5usize, v in 0..100i32) {
        let mut world = World::new();
        let set = resolve(&mut world, &levels);
        let Some(w) = set.get("visibility".as_bytes()).and_then(|r| r.winner.clone()) else { return Ok(()) };
        let mut more = levels.clone();
        let depth = at.min(more.len() - 1);
        // One priority lower ranks below the winner whatever else it has.
        more[depth].push((w.rank.priority - 1, true, (0, 0), v));
        let set2 = resolve(&mut world, &more);
        let w2 = set2.get("visibility".as_bytes()).and_then(|r| r.winner.clone()).expect("still defined");
        prop_assert_eq!(w2.rank, w.rank);
        prop_assert_eq!(w2.value, w.value);
    }

    /// At equal priority a connection beats a plain attribute, whatever their depths; and a
    /// deeper plain definition beats a shallower one only at equal priority.
    #[test]
    fn connection_and_depth_laws(p in -2..3i32, q in -2..3i32, shallow in 0..3usize, extra in 1..3usize) {
        let mut world = World::new();
        let deep = shallow + extra;
        let mut levels = vec![Vec::new(); deep + 1];
        levels[shallow].push((p, true, (0, 0), 1));
        levels[deep].push((p, false, (0, 0), 2));
        let w = resolve(&mut world, &levels).get("visibility".as_bytes()).and_then(|r| r.winner.clone()).expect("defined");
        prop_assert!(w.rank.connection, "the connection wins at equal priority");

        let mut levels = vec![Vec::new(); deep + 1];
        levels[shallow].push((p, false, (0, 0), 1));
        levels[deep].push((q, false, (0, 0), 2));
        let w = resolve(&mut world, &levels).get("visibility".as_bytes()).and_then(|r| r.winner.clone()).expect("defined");
        let deep_wins = w.rank.depth == deep as u32;
        prop_assert_eq!(deep_wins, q >= p, "p={} q={}", p, q);
    }
}
