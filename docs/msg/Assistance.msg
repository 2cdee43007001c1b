# rehab/device/<id>/cmd/assistance, CDR little-endian. Protocol version 2. See docs/protocol.md.
uint32 version
uint32 enabled
uint64 sequence
float64[6] reference_position
float64[6] reference_velocity
float64[6] start
float64[6] target
float64 stiffness
float64 damping
float64[6] side_stiffness
