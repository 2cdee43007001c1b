## The therapist's reports (PDF and HTML): `rehab report`, the console's Write report.
## The CSV files beside them stay in English with decimal points: they are data for scripts.

report-page = { $footer } — page { $page } of { $pages }
report-unknown-date = unknown date
report-of = { $done } of { $total }
report-none = –

## The session report

report-session-title = Session report — patient { $patient }
report-session-summary = { $date }, { $game } game on the { $profile } device, { $seconds } s ({ $minutes } min); { $side } arm
report-session-footer = { $title }, { $date }; rehab { $version }
report-cut = The recording was cut: { $why }
report-no-reaches = Per-reach indicators: { $why }.
report-emg-failed = Muscle activity (EMG): { $why }.
report-reaches = { $outward } outward reaches, { $reached } reached the target
report-desired-path = desired path
report-hand-paths = Hand paths (top view)
report-hand-paths-title = Hand paths over the desired paths
report-x-right = x (m), + to the patient's right
report-y-forward = y (m), + forward
report-direction-count = { $direction } (n = { $n })
report-velocity-heading = Velocity profiles, averaged per direction
report-velocity-title = Hand speed over the reach (from target shown to reached)
report-normalised-time = normalised time (0 = target shown, 1 = reached)
report-speed-axis = speed (m/s)
report-toward = toward
report-reached = reached
report-column-time = time s
report-column-aim = aim °
report-column-nmd = NMD
report-column-speed-metric = speed m.
report-column-peaks = peaks
report-column-sparc = SPARC
report-column-path-ratio = path ratio
report-indicators-heading = Indicators per direction (means of the outward reaches)
report-indicators-legend = time: target shown to reached, s; aim: aiming angle, °; NMD: normalised mean deviation; speed m.: mean/peak speed; peaks: speed peaks; path ratio: actual/straight length
report-hand-path = Hand path (top view)
report-hand-path-title = Hand path over the session
report-hand = hand
report-force-heading = Interaction force
report-force-title = Force the patient applied to the handle
report-time-axis = time (s)
report-force-axis = force (N)
report-measure = measure
report-unit = unit
report-count = count
report-mean = mean
report-min = min
report-max = max
report-first = first
report-last = last
report-measurements-heading = Measurements of the exercise
report-muscle = muscle
report-rms = RMS µV
report-normalised-to = normalised to
report-mean-activation = mean activation
report-peak-activation = peak activation
report-active-seconds = active s
report-median-frequency = median frequency Hz
report-fatigue-index = fatigue index Hz/s
report-mvc = MVC { $microvolts } µV
report-session-peak = session peak
report-emg-heading = Muscle activity (surface EMG)
report-emg-note = { $seconds } s at { $rate } Hz; { $missing } scans missing. Activation: the envelope (rectified, 10 Hz low-pass) over the muscle's MVC where it was measured, else over the session's peak. Median frequency and fatigue index over the 1 s windows with a mean activation of at least { $active }. Co-contraction index: { $pairs }.
report-no-pair = no opposing pair
report-joint = joint
report-from-degrees = from °
report-to-degrees = to °
report-range-of-motion = range of motion
report-of-anatomical = { $percent } % of its anatomical range
report-joints-heading = The arm's joints
report-joint-still = a joint does not move
report-joints-note-measured = The arm reconstructed from the hand and the upper-arm accelerometer ({ $samples } samples; 004 ch. 4). Inter-joint coordination (Pearson's r of the angles): { $pairs }. Mean manipulability of the hand: w1 { $w1 } m³, w2 { $w2 } (0 isotropic, 1 singular). Anatomical ranges: AAOS norms.
report-joints-note-estimated = The arm reconstructed from the hand (no accelerometer: the elbow estimated, angles approximate) ({ $samples } samples; 004 ch. 4). Inter-joint coordination (Pearson's r of the angles): { $pairs }. Mean manipulability of the hand: w1 { $w1 } m³, w2 { $w2 } (0 isotropic, 1 singular). Anatomical ranges: AAOS norms.

## The period report

report-period-title = Progress report — patient { $patient }
report-period-footer = { $title }, { $from } to { $to }; rehab { $version }
report-period-footer-blinded = { $title }, { $from } to { $to } (blinded); rehab { $version }
report-unusable = Recordings that could not be used: { $list }.
report-period = Period { $from } to { $to }
report-patient = Affected side { $side }; stroke { $stroke }; admitted { $admitted }
report-patient-group = Affected side { $side }; stroke { $stroke }; admitted { $admitted }; study group { $group }
report-adherence-heading = Adherence
report-adherence = sessions completed: { $completed } of { $planned } planned ({ $ratio }); started: { $started }; { $minutes } active minutes
report-no-prescription = no prescription in the period
report-date = date
report-game = game
report-status = status
report-active-minutes = active min
report-cycles = cycles
report-status-running = running
report-status-completed = completed
report-status-stopped = stopped
report-status-failed = failed
report-sessions-heading = Sessions
report-no-sessions = No sessions in the period.
report-trends-heading = Movement indicators across sessions
report-per-direction = { $indicator } per direction
report-session-axis = session (in the period)
report-indicator = indicator
report-change = change
report-beyond-mdc = beyond MDC
report-trend-time = time to target (s)
report-trend-path-ratio = path length ratio
report-trend-speed-metric = speed metric
report-trend-peak-speed = peak speed (m/s)
report-yes = yes
report-no = no
report-one-session = one session
report-no-mdc = no MDC known
report-mdc-note = MDC: the minimal detectable change (Armeo study, 42.6 % for time, path and speed; configurable per lab).
report-sessions = sessions
report-emg-trends-heading = Muscle activity across sessions (EMG)
report-emg-trends-note = Activation: the envelope over the muscle's MVC (or the session's peak); median frequency in Hz; fatigue index in Hz/s; co-contraction index of opposing muscles. No minimal detectable change is known for these.
report-joint-trends-heading = The arm's joints across sessions
report-joint-trends-note = Range of motion: the fraction of the joint's anatomical range (AAOS) used; coordination: Pearson's r of two joints' angles (004); manipulability w1 in m³, w2 from 0 (isotropic) to 1 (singular). No minimal detectable change is known for these.
report-latest-session = Latest session ({ $date })
report-diagnostics-heading = Diagnostics: range of motion and maximum force
report-no-diagnostics = No diagnostics in the period.
report-axis = axis
report-range-m = range (m)
report-force-positive = force + (N)
report-force-negative = force − (N)
report-diagnostic-change = { $axis }: range { $range }, force + { $push }, force − { $pull } since the first measurement
report-axis-named = axis { $axis }
report-rom-title = Active range of motion per measurement
report-measurement-axis = measurement (in the period)
report-rom-axis = range of motion (m)
report-scales-heading = Clinical scales
report-no-assessments = No assessments in the period.
report-vas-pain = VAS pain

## Words inside the indicators' names (`shoulder_abduction.rom`: each part on its own); a part
## with no message here is written as it is, its underscores as spaces.

report-term-shoulder-abduction = shoulder abduction
report-term-shoulder-flexion = shoulder flexion
report-term-shoulder-rotation = shoulder rotation
report-term-elbow-flexion = elbow flexion
report-term-forearm-pronation = forearm pronation
report-term-wrist-deviation = wrist deviation
report-term-wrist-flexion = wrist flexion
report-term-rom = range of motion
report-term-coordination = coordination
report-term-manipulability-w1 = manipulability w1
report-term-manipulability-w2 = manipulability w2
report-term-mean-activation = mean activation
report-term-median-frequency-hz = median frequency Hz
report-term-fatigue-index-hz-per-s = fatigue index Hz/s
report-term-co-contraction = co-contraction

## The clock's directions

report-compass-n = N
report-compass-ne = NE
report-compass-e = E
report-compass-se = SE
report-compass-s = S
report-compass-sw = SW
report-compass-w = W
report-compass-nw = NW
report-compass-centre = centre
