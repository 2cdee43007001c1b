//! The ROS 2 message definitions (`ros2msg`) of the CDR messages, from `docs/msg/`: the schemas
//! a recording's CDR channels and a live view's carry, so that Foxglove and the ROS 2 tools
//! decode them without this project's code.

/// The definition of `rehab_msgs/msg/{name}` (`DeviceState`, `ProxyCommand`, `Assistance`,
/// `EmgBlock`, `ArmJoints`, `HapticTick`), with the definitions it uses after it; `None` for
/// another name.
pub fn ros2_message_definition(name: &str) -> Option<String> {
    let plane = include_str!("../../../docs/msg/Plane.msg");
    Some(match name {
        "DeviceState" => include_str!("../../../docs/msg/DeviceState.msg").to_owned(),
        "EmgBlock" => include_str!("../../../docs/msg/EmgBlock.msg").to_owned(),
        "ArmJoints" => include_str!("../../../docs/msg/ArmJoints.msg").to_owned(),
        "HapticTick" => include_str!("../../../docs/msg/HapticTick.msg").to_owned(),
        "ProxyCommand" => format!(
            "{}\n{}\nMSG: rehab_msgs/Plane\n{plane}",
            include_str!("../../../docs/msg/ProxyCommand.msg"),
            "=".repeat(80)
        ),
        "Assistance" => include_str!("../../../docs/msg/Assistance.msg").to_owned(),
        _ => return None,
    })
}
