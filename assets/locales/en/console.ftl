# The therapist's console. Every message here has its twin in the other languages (a test fails
# otherwise). Engineering names that a therapist types or reads in files (a profile's name, a
# preset's file) are shown as they are.

## The console's sections

console-title = Therapist console
console-language = Console language
console-patients = Patients
console-sound = Sound and attention
console-patient-screen = Patient's screen
console-events = Events
console-own-window = Console in its own window (F4)
console-beside-game = Back beside the game (F4)
console-assistant-alert = Assistant: { $alert }
console-acknowledge = Acknowledge

## The device

device-line = Device { $id } ({ $profile })
device-line-simulated = Device { $id } ({ $profile }, simulated)
device-safety = Safety: { $state } — { $what }
device-no-data = No data from the device: check that it is on and connected, then Reset
device-running = Running
device-idle = Idle: press Reset to arm
device-stopped = Stopped ({ $cause }): make the patient safe, then Reset to continue
device-waiting = Waiting for the device
device-not-secured = Not secured: the device listens on { $endpoint } without TLS (--insecure-network); anyone on that network can command it
device-emergency-stop = Emergency stop
device-reset = Reset
safety-unknown = unknown
simulator-profile = Profile
simulator-virtual-patient = Virtual patient
simulator-apply = Apply
simulator-plays = Virtual patient plays (off: drag with the mouse)

## The exercise

exercise-choice = Exercise
exercise-difficulty = Difficulty
difficulty-easy = Easy
difficulty-medium = Medium
difficulty-hard = Hard
difficulty-sets = { $level } sets { $what }
exercise-cannot-start = Cannot start: { $why }
exercise-start = Start
exercise-pause = Pause
exercise-resume = Resume
exercise-stop = Stop
group-task = Task
group-help = Help from the robot
group-feel = Feel
group-safety = Safety
group-advanced = Advanced
parameter-range = between { $low } and { $high }
parameter-refused = { $label } must be { $range } ({ $value } was set)
group-advanced-locked = Advanced (locked while the session runs)

## Presets

preset-save = Save preset
preset-rename = Rename
preset-duplicate = Duplicate
preset-delete = Delete
preset-really-delete = Really delete?
preset-name = Preset name
preset-only-for = only for { $patient }
preset-folder = Presets go to { $folder }

## Sound and the patient's screen

sound-mute = Mute
sound-volume = Volume
sound-rhythm = Rhythm: a steady beat, louder at the start and the end of each exercise
sound-neglected-side = Neglected side:
screen-language = Language (screen and voice)
screen-text-size = Text size:
screen-text-normal = normal
screen-text-large = large
screen-text-larger = larger
screen-high-contrast = High contrast (white and yellow on black)

## The plots

plot-smoothed = Smoothed for reading ({ $hz } Hz low-pass; recorded raw)
plot-freeze = Freeze
plot-frozen = Frozen: live
plot-freeze-hint = Hold the traces to zoom and drag back through them
plot-position = Position
plot-velocity = Velocity
plot-measured-force = Measured force
plot-coupling-force = Coupling force
plot-reference = reference
plot-time = time, s

## The patients' records

patients-neglect = Neglected side (arrow and cue towards it):
patients-language = Language (screen and voice):
patients-the-consoles = the console's
patients-program = Therapy program
patients-new-assessment = New assessment
patients-in-use = Sessions are recorded for this patient
patients-use = Use for sessions
patients-register-heading = Register a patient
patients-search = Search
patients-none-match = no patients match
patients-date = Date (YYYY-MM-DD)
patients-notes = Notes
patients-save-assessment = Save assessment
patients-assessment-saved = assessment saved
patients-not-saved = not saved: { $why }
patients-pseudonym = Pseudonymous id
patients-affected-side = Affected side
patients-neglected-side = Neglected side
patients-language-short = Language
patients-upper-arm = Upper arm, m
patients-forearm = Forearm, m
patients-hand = Hand, m
patients-stroke-date = Stroke date (YYYY-MM-DD)
patients-admission-date = Admission date
patients-study-group = Study group
patients-register = Register
patients-registered = registered { $patient }
patients-not-registered = not registered: { $why }
patients-heading = Patient { $patient }
patients-body = affected side { $side }; upper arm { $upper } m, forearm { $forearm } m, hand { $hand } m
patients-neglected = neglected side: { $side }
patients-no-neglect = no neglect recorded
patients-dates = stroke { $stroke }, admitted { $admitted }
patients-dates-group = stroke { $stroke }, admitted { $admitted }; study group { $group }
patients-progress = Diagnostics, latest (change since the first):
patients-progress-line = { $axis }: range { $range } ({ $range_change }), force + { $push } N ({ $push_change }), − { $pull } N ({ $pull_change })
patients-no-assessments = no assessments yet
patients-fim = FIM { $total } (motor { $motor })
side-none = none
side-left = left
side-right = right

## The patient's therapy program

program-diagnostics = Diagnostics
program-measure = Measure range and strength
program-taught-paths = Taught paths
program-path-line = { $name } ({ $points } via points)
program-replay-passively = Replay { $name } passively
program-teach-new = Teach a new path
program-teaching = Teaching: move the limb and mark each via point (M key); { $marked } marked
program-mark-via-point = Mark via point
program-finish-teaching = Finish teaching
program-cancel-teaching = Cancel teaching
program-path-taught = Path taught: { $points } via points
program-path-name = Path name
program-save-path = Save path
program-prescriptions = Prescriptions
program-no-prescriptions = no prescriptions yet
program-start = Start { $name }
program-end = End
program-new-prescription = New prescription
program-sessions = Sessions
program-adherence = last 4 weeks: { $completed } of { $planned } planned sessions completed, { $minutes } active minutes
program-adherence-ratio = last 4 weeks: { $completed } of { $planned } planned sessions completed ({ $percent } %), { $minutes } active minutes
program-running = running
program-completed = completed
program-stopped-early = stopped early
program-failed = FAILED ({ $why })
program-no-reason = no reason recorded
program-session-line = { $started } { $game }: { $status }, { $minutes } active min, { $done } of { $planned } cycles
program-report = Report
program-from = From
program-to = To
program-blinded = Blinded (hide the study group)
program-write-report = Write report
program-open-report = Open report
program-name = Name
program-sessions-per-week = Sessions per week
program-first-day = First day
program-last-day = Last day (empty: open)
program-cycles = Cycles
program-exercise-time = Exercise time per cycle, s
program-rest-time = Rest per cycle, s
program-repetitions = Repetitions per cycle (0: the exercise's own)
program-exercises-ticked = Exercises, in the order ticked:
program-prescribe = Prescribe
program-prescription = { $name }: { $cycles } × ({ $exercise } s + { $rest } s rest) of { $exercises }; { $per-week } a week from { $from }
program-prescription-until = { $name }: { $cycles } × ({ $exercise } s + { $rest } s rest) of { $exercises }; { $per-week } a week from { $from } to { $to }
program-ended = ended

## The ward view and the bedside console's ward line

ward-heading = Ward — { $stations } stations
ward-linked = linked to the ward's router
ward-not-linked = NOT linked to the ward's router
ward-stop-all = STOP ALL ROBOTS
ward-live = { $station } — live
ward-close = Close
ward-confirm = { $verb } the session at { $station }?
ward-station-stop-wins = The station's own STOP always wins.
ward-yes = Yes, { $verb }
ward-cancel = Cancel
ward-nothing-sent = not linked to a ward: nothing sent
ward-stop-sent = STOP sent to { $station }
ward-stop-all-sent = STOP sent to every robot of the ward
ward-asked = { $verb } asked of { $station }
ward-failed = { $what } FAILED: { $why }
ward-alarm-spoken = Station { $station }: { $what }
ward-needs-you = needs you
ward-start = Start
ward-pause = Pause
ward-resume = Resume
ward-end = End
ward-start-lower = start
ward-pause-lower = pause
ward-resume-lower = resume
ward-end-lower = end
ward-close-live = Close live view
ward-open-live = Live plots and events
ward-robot = robot: { $state }
ward-robot-cause = robot: { $state } — { $cause }
ward-no-app = no app connected
ward-not-heard = not heard from yet
ward-last-heard = last heard { $seconds } s ago
ward-stop-station = STOP { $station }
ward-action-station = { $verb } { $station }
ward-waiting-state = waiting for the station's state…
ward-position = Position [{ $unit }]
ward-force = Person's force [{ $unit }]
ward-events = Events
ward-no-events = none since the view opened
ward-patient = patient { $patient }
ward-no-exercise = no exercise running
ward-exercise-line = { $exercise } — { $activity } — { $minutes } min { $seconds } s
ward-patient-idle = the patient has not moved for a while
ward-line-not-linked = Ward: NOT linked to the router
ward-line-all-well = Ward: { $stations } stations, all well
ward-line-attention = Ward: { $stations } stations, { $needing ->
    [one] 1 needs attention
   *[other] { $needing } need attention
}
ward-close-window = Close the ward (F3)
ward-open-window = Ward view (F3)
attention-fault = FAULT
attention-stopped = stopped
attention-unreachable = not reachable
attention-idle = patient idle
attention-playing = playing
attention-ready = ready

## The console's event log (each line in the console's language when it was logged; the
## device's and the files' own messages inside them stay as they are)

log-recorded-for = Sessions are now recorded for patient { $patient }
log-reset-arming = Reset; arming
log-preset-saved = Preset saved to { $file }
log-preset-not-saved = Preset not saved: { $error }
log-cannot-start = Cannot start: { $error }
log-exercise-started = Exercise started
log-assistant-alert = ASSISTANT ALERT: { $alert }
log-assistant = Assistant: { $words }
log-speech-failed = Speech ({ $program }): { $error }
log-safety = Safety: { $state } ({ $cause })
log-device-refused = The device refused { $key }: { $reason }
log-via-point-button = Via point marked from the device's button
log-no-preset = No exercise preset named { $name }
log-recording-to = Recording to { $file }
log-not-recorded = NOT RECORDED: { $error }
log-not-recorded-queue = NOT RECORDED: the haptic thread's command queue is full
device-arm-measured = Arm: reconstructed from the hand and the upper-arm accelerometer
device-arm-estimated = Arm: no accelerometer, elbow estimated as low as the hand allows (joint angles approximate)
device-loop-stats = Device loop { $rate } Hz: p99 late { $p99 } µs, max { $max } µs, overruns { $overruns }, drops { $drops }
haptic-thread-stats = Haptic thread { $ticks } ticks: overruns { $overruns }, max late { $late } µs, work { $work } µs

## The outcome of the program's actions (what they quote, the records' errors, stays as it came)

outcome-prescribed = Prescribed { $name }
outcome-not-prescribed = Not prescribed: { $error }
outcome-path-saved = Path { $name } saved
outcome-path-not-saved = Path not saved: { $error }
outcome-report-written = Report written to { $file }
outcome-no-report = No report: { $error }
outcome-cannot-open = Cannot open { $file }: { $error }
outcome-session-not-recorded = Session not in the records: { $error }
outcome-diagnostics-stored = Diagnostics stored
outcome-session-not-written = Session not written: { $error }
outcome-records-unavailable = Records unavailable: { $error }
