# rehab/device/<id>/state, CDR little-endian. Protocol version 2. See docs/protocol.md.
uint32 version
uint32 dof
uint64 sequence
float64 time
float64[6] position
float64[6] velocity
float64[6] measured_force
float64[6] rendered_force
float64[6] motor_force
float64 coupling_gain
float64 proxy_age
uint64 proxy_sequence
uint8 safety_state
uint8 safety_cause
uint8 accelerometer
float64 upper_arm_acceleration
