# The recording's /haptic/tick (CDR little-endian; JSON {"tick", "state_sequence"} in recordings
# written before it): one haptic tick of the app and the device state it used.
uint64 tick
# The sequence of the state sample the tick used (0: none yet).
uint64 state_sequence
