# rehab/device/<id>/sim/arm_truth and the recording's /arm/joints, CDR little-endian. Protocol version 2.
# The arm's joint angles, rad (004 §4.2.1). See docs/protocol.md.
uint32 version
uint32 measured_swivel
uint64 sequence
float64 time
float64[7] joints
float64 swivel
