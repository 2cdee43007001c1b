# What the patient reads and hears: the games' lines on the patient's screen, the patient view's
# own words, and the virtual assistant. Every message here has its twin in the other languages
# (a test fails otherwise). Numbers arrive already written in the language's own way.

## The patient view

patient-welcome = Welcome — your therapist will start the exercise
robot-not-connected = The robot is not connected
try-again = Try again
stopped-rest = Stopped — rest your arm; your therapist will restart
robot-not-answering = The robot does not answer — please wait for your therapist
progress-of = { $done } of { $total }
emergency-stop = STOP
emergency-stop-hint = Emergency stop (space bar)
view-choice = View
view-game = game's
view-top = top
view-perspective = perspective
view-first-person = first person
view-third-person = third person
view-console-left = console on the left

## The games' lines

clock-reach = Reach for the yellow target — { $current } of { $total }
clock-done = Well done: { $reached } of { $total } reached
circle-draw = Draw the circle — { $current } of { $total }
maze-find = Find the way to the green goal
maze-solved = Well done! Score { $score } %, { $touches ->
    [one] one wall touch
   *[other] { $touches } wall touches
}
maze-time-up = Time is up — good effort
drinking-reach-glass = Reach for the glass and hold it
drinking-carry = Bring the glass to your mouth — gently
drinking-drink = Hold it there and drink
drinking-return-glass = Put the glass back on the green mark
drinking-return-rest = Bring your hand back to rest
drinking-done = Well done!
drinking-failed = Good effort — let us try again
seconds-left = { $seconds } s
drinking-score = Score { $score } % — { $kept } % of the water kept
wiping-wipe = Wipe the table clean
wiping-pressure = Pressure { $force } N — { $cue }
wiping-press-gently = press more gently
wiping-press-harder = press a little harder
wiping-good-pressure = good pressure
wiping-spotless = Spotless! Score { $score } %
wiping-partly = { $cleaned } of { $total } patches clean — good effort
block-push = Push the block to the green line
block-return = Well done. Now bring your leg back
block-done = Finished: { $reached } of { $total } pushes on the line
gates-steer = Steer the boat through the yellow gate with your wrist
gates-done = Finished: { $passed } of { $total } gates
bricks-catch = Catch the ball with your foot. Bricks left: { $left }
bricks-done = Finished: { $broken } of { $total } bricks
teach-rest = Teaching: move the arm to the rest position and mark it
teach-via = Teaching: move the arm and mark each via point ({ $marked } marked)
teach-done = Path taught: { $points } points
get-ready = Get ready
done-of = Done — { $done } of { $total }
rest-seconds = Rest — { $seconds } s
isotonic-push-out = Push out against { $load } N — { $current } of { $total }
isotonic-come-back = Come back against { $load } N — { $current } of { $total }
path-approach = Moving to the start
path-passive = Relax, the robot moves your arm
path-assisted = Move with the robot
path-active = Follow the ball
path-progress = { $current } of { $total } — resistance { $force } N
path-rest = Rest
path-break = Break — { $seconds } s
isometric-ready = Get ready to push
isometric-push = Push and hold
isometric-progress = Force { $force } of { $target } N — held { $held } of { $hold } s
isometric-done = Done — held { $held } of { $total }
isokinetic-push-out = Push out
isokinetic-pull-back = Pull back
isokinetic-progress = Force { $force } N — it moves above { $threshold } N ({ $current } of { $total })
isokinetic-relax = Relax, coming back ({ $current } of { $total })
diagnostics-range = Move as far as you can in every direction — { $seconds } s
diagnostics-rest = Rest — next: push { $direction }
diagnostics-push = Push { $direction } as hard as you can — { $force } N
diagnostics-done = Measured — thank you
direction-right = to the right
direction-left = to the left
direction-forward = forward
direction-back = back toward you
direction-up = up
direction-down = down
plan-cycle = Cycle { $current } of { $total } — { $left } left
plan-complete = Session complete — well done
plan-cycles = { $done } of { $total } cycles
plan-rest = Rest — { $left }
plan-next = Next: { $game }

## Games by name, as the patient is told what comes next

game-clock = the clock
game-circle = the circle
game-maze = the maze
game-drinking = drinking from a glass
game-wiping = wiping the table
game-isometric = pushing and holding
game-isokinetic = pushing at a steady speed
game-isotonic = pushing against a load
game-path = the guided path
game-teach = teaching a path
game-diagnostics = measuring your arm
game-plan = today's session
game-block = pushing the block
game-bricks = the bricks
game-gates = the boat and the gates

## The virtual assistant

assistant-onboarding = Welcome! This robot helps you exercise your arm. Hold the handle and follow the screen. You can stop at any time: the robot stops when you let go or when the red button is pressed.
rules-clock = Move the ball to the yellow target, then back to the centre. The robot helps if you need it.
rules-circle = Draw the circle with your hand, going round the way the arrow shows.
rules-maze = Find the way out of the maze. You will feel the walls.
rules-drinking = Take the glass, bring it to your mouth and put it back on the table, gently so nothing spills.
rules-wiping = Wipe the table clean: press down a little and move over the dirty patches.
rules-isometric = Push against the handle until the bar reaches the line, and hold it there.
rules-isokinetic = Push, and the handle moves at a steady speed. Keep pushing to keep it moving.
rules-isotonic = Push the handle to the end against the load, then bring it back slowly.
rules-path = Relax and let the robot guide your arm along the path. Move with it when you can.
rules-teach = Your therapist will move your arm. Just relax.
rules-diagnostics = First move as far as you can in every direction, then push as hard as you can where the screen says.
rules-plan = Today's session has several parts with rests in between. The screen shows what comes next.
rules-block = Push the block with your foot until it stops on the green line.
rules-bricks = Move your foot to catch the ball with the paddle and break all the bricks.
rules-gates = Bend your wrist to steer the boat through each yellow gate.
assistant-quicker = That was quicker than before: { $seconds } s. Well done!
assistant-best = Your best today: { $score } %!
assistant-part-done = That part is done. Rest a moment.
assistant-all-done = Finished: all { $total } done. Well done!
assistant-some-done = Finished: { $reached } of { $total } done. Thank you!
assistant-idle-alert = The patient has not moved or pushed for { $seconds } s: please check on them
