# rehab/device/<id>/emg, CDR little-endian. Protocol version 2. About 50 blocks a second.
# Surface EMG, electrode volts (the amplifier's gain divided out), `channels` samples per scan,
# interleaved; scan k of the block was taken at device time `time + k / rate_hz`. A gap between one
# block's first_scan + its scans and the next block's first_scan is scans lost; lost_scans counts
# them since the acquisition began. The montage (names, muscles, gains) is the emg/montage reply.
uint32 version
uint32 channels
uint64 first_scan
float64 time
float64 rate_hz
uint64 lost_scans
float32[] samples
