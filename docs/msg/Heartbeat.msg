# rehab/device/<id>/cmd/heartbeat, cmd/ping and pong, CDR little-endian. Protocol version 2.
uint32 version
uint32 reserved
uint64 sequence
float64 sender_time
