# rehab/device/<id>/cmd/proxy, CDR little-endian. Protocol version 2. See docs/protocol.md.
uint32 version
uint32 plane_count
uint64 sequence
float64[6] position
float64[6] velocity
float64 coupling_stiffness
float64 coupling_damping
Plane[4] planes
