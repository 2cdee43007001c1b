use super::*;
use foxglove::Decode;
use rehab_device::protocol::DeviceStateMsg;
use rehab_games::scene::Colour;
use std::sync::Arc;

type Sent = Vec<(&'static str, u64, Vec<u8>)>;

fn run(view: &mut FoxgloveView, t: u64, record: &Record) -> Sent {
    let mut sent = Vec::new();
    view.on_record::<()>(t, record, &mut |topic, t, data| {
        sent.push((topic, t, data.to_vec()));
        Ok(())
    })
    .unwrap();
    sent
}

fn state(p: [f64; 3]) -> Record {
    Record::State(DeviceStateMsg {
        dof: 3,
        position: [p[0], p[1], p[2], 0.0, 0.0, 0.0],
        ..Default::default()
    })
}

fn ball(name: &str, x: f64) -> SceneItem {
    SceneItem {
        name: name.into(),
        shape: Shape::Sphere { radius: 0.02 },
        position: [x, 0.1, 0.0],
        colour: Colour::TARGET,
        material: Default::default(),
    }
}

fn scene(items: Vec<SceneItem>) -> Record {
    Record::Scene(Arc::new(Scene {
        items,
        text: vec![rehab_games::language::Phrase::Words(
            "Reach the yellow target".into(),
        )],
        camera: Default::default(),
    }))
}

fn update(sent: &Sent) -> SceneUpdate {
    let (_, _, data) = sent
        .iter()
        .find(|(topic, _, _)| *topic == foxglove_topic::SCENE)
        .unwrap();
    SceneUpdate::decode(data.as_slice()).unwrap()
}

#[test]
fn the_hands_pose_and_transform_are_the_states_position_at_most_every_period() {
    let mut view = FoxgloveView::new(None, None);
    let first = run(&mut view, 0, &state([0.1, -0.2, 0.03]));
    let hand = first
        .iter()
        .find(|(topic, _, _)| *topic == foxglove_topic::HAND)
        .unwrap();
    let poses = PosesInFrame::decode(hand.2.as_slice()).unwrap();
    let p = poses.poses[0].position.unwrap();
    assert_eq!((p.x, p.y, p.z), (0.1, -0.2, 0.03));
    assert_eq!(poses.frame_id, DEVICE_FRAME);
    let transforms: Vec<FrameTransform> = first
        .iter()
        .filter(|(topic, _, _)| *topic == foxglove_topic::TRANSFORMS)
        .flat_map(|(_, _, d)| FrameTransforms::decode(d.as_slice()).unwrap().transforms)
        .collect();
    let handle = transforms
        .iter()
        .find(|t| t.child_frame_id == HANDLE_FRAME)
        .unwrap();
    assert_eq!(handle.parent_frame_id, DEVICE_FRAME);
    assert_eq!(handle.translation.unwrap().x, 0.1);
    assert!(transforms.iter().any(|t| t.parent_frame_id == WORLD_FRAME));
    // One millisecond later: within the period, nothing; at the period, the next pose.
    assert!(run(&mut view, 1_000_000, &state([0.2, 0.0, 0.0])).is_empty());
    let next = run(&mut view, POSE_PERIOD_NS, &state([0.3, 0.0, 0.0]));
    assert!(
        next.iter()
            .any(|(topic, t, _)| *topic == foxglove_topic::HAND && *t == POSE_PERIOD_NS)
    );
}

#[test]
fn scene_entities_are_sent_when_they_change_and_deleted_when_they_go() {
    let mut view = FoxgloveView::new(None, None);
    let first = update(&run(
        &mut view,
        0,
        &scene(vec![ball("a", 0.0), ball("b", 0.1)]),
    ));
    let ids: Vec<&str> = first.entities.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, ["a", "b", TEXT_ENTITY]);
    // As drawn: on the position grid (the games' scenes are; this test's is not).
    let radius =
        rehab_device::protocol::grid::on_grid(0.02, rehab_device::protocol::grid::POSITION_PLACES);
    assert_eq!(first.entities[0].spheres[0].size.unwrap().x, 2.0 * radius);
    // Only b moved; a is not sent again; then a goes.
    let second = update(&run(
        &mut view,
        16_000_000,
        &scene(vec![ball("a", 0.0), ball("b", 0.2)]),
    ));
    let ids: Vec<&str> = second.entities.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, ["b"]);
    let third = update(&run(&mut view, 32_000_000, &scene(vec![ball("b", 0.2)])));
    assert!(third.entities.is_empty());
    assert_eq!(third.deletions.len(), 1);
    assert_eq!(third.deletions[0].id, "a");
    // Nothing changed: no update at all; a second on, every entity again.
    assert!(run(&mut view, 48_000_000, &scene(vec![ball("b", 0.2)])).is_empty());
    let keyframe = update(&run(
        &mut view,
        KEYFRAME_PERIOD_NS,
        &scene(vec![ball("b", 0.2)]),
    ));
    assert_eq!(keyframe.entities.len(), 2);
}

#[test]
fn repeated_names_get_their_own_ids_and_shapes_their_primitives() {
    let segment = SceneItem {
        name: "path".into(),
        shape: Shape::Segment {
            from: [0.0, 0.0, 0.0],
            to: [0.1, 0.0, 0.0],
            width: 0.01,
        },
        position: [0.0; 3],
        colour: Colour::PATH_PENDING,
        material: Default::default(),
    };
    let cylinder = SceneItem {
        name: "glass".into(),
        shape: Shape::Cylinder {
            half_height: 0.05,
            radius: 0.03,
            axis: [1.0, 0.0, 0.0],
        },
        ..segment.clone()
    };
    let s = Scene {
        items: vec![segment.clone(), segment, cylinder],
        ..Default::default()
    };
    let entities = scene_entities(&s);
    let ids: Vec<&String> = entities.keys().collect();
    assert_eq!(ids, ["glass", "path", "path#2"]);
    let line = &entities["path"].lines[0];
    assert_eq!(line.points.len(), 2);
    assert_eq!(line.thickness, 0.01);
    let c = &entities["glass"].cylinders[0];
    assert_eq!(c.size.unwrap().z, 0.1);
    // z turned onto x: a quarter turn about y.
    let q = c.pose.unwrap().orientation.unwrap();
    assert!(
        // A drawn rotation's components are on the 2⁻²⁰ grid.
        (q.y - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6,
        "{q:?}"
    );
}

#[test]
fn every_channel_has_a_protobuf_schema_with_its_descriptor() {
    let channels = channels();
    assert_eq!(channels.len(), 5);
    for c in channels {
        assert_eq!(c.schema.encoding, "protobuf");
        assert!(c.schema.name.starts_with("foxglove."), "{}", c.schema.name);
        assert!(!c.schema.data.is_empty());
    }
}

#[test]
fn game_events_and_safety_changes_go_to_the_log() {
    use rehab_device::control_loop::{SafetyCause, SafetyState};
    use rehab_device::protocol::StatusMsg;
    let mut view = FoxgloveView::new(None, None);
    let event = Record::Event(rehab_games::event::GameEvent {
        time: 1.0,
        kind: rehab_games::event::EventKind::TargetShown {
            reach: 0,
            direction: "N".into(),
        },
    });
    let sent = run(&mut view, 5, &event);
    let log = Log::decode(sent[0].2.as_slice()).unwrap();
    assert_eq!(
        (sent[0].0, log.level, log.name.as_str()),
        (foxglove_topic::LOG, 2, "game")
    );
    assert!(log.message.contains("target_shown"), "{}", log.message);
    let stop = Record::Status(StatusMsg::new(
        1.0,
        SafetyState::Stopped,
        SafetyCause::Watchdog,
    ));
    let log = Log::decode(run(&mut view, 6, &stop)[0].2.as_slice()).unwrap();
    assert_eq!(log.level, 3);
    assert!(
        log.message.starts_with("safety: stopped (watchdog"),
        "{}",
        log.message
    );
    let armed = Record::Status(StatusMsg::new(2.0, SafetyState::Armed, SafetyCause::None));
    let log = Log::decode(run(&mut view, 7, &armed)[0].2.as_slice()).unwrap();
    assert_eq!((log.level, log.message.as_str()), (2, "safety: armed"));
}
