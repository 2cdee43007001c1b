# Ciò che il paziente legge e ascolta: le righe dei giochi sullo schermo del paziente, le parole
# della vista del paziente e l'assistente virtuale. Ogni messaggio ha il suo gemello nelle altre
# lingue (altrimenti un test fallisce). I numeri arrivano già scritti alla maniera della lingua.

## La vista del paziente

patient-welcome = Benvenuto — il terapista avvierà l'esercizio
robot-not-connected = Il robot non è collegato
try-again = Riprova
stopped-rest = Fermo — riposa il braccio; il terapista ripartirà
robot-not-answering = Il robot non risponde — attendi il terapista
progress-of = { $done } di { $total }
emergency-stop = STOP
emergency-stop-hint = Arresto di emergenza (barra spaziatrice)
view-choice = Vista
view-game = del gioco
view-top = dall'alto
view-perspective = prospettiva
view-first-person = in prima persona
view-third-person = in terza persona
view-console-left = console a sinistra

## Le righe dei giochi

clock-reach = Raggiungi il bersaglio giallo — { $current } di { $total }
clock-done = Bravo: { $reached } di { $total } raggiunti
circle-draw = Disegna il cerchio — { $current } di { $total }
maze-find = Trova la strada fino al traguardo verde
maze-solved = Bravo! Punteggio { $score } %, { $touches ->
    [one] un tocco della parete
   *[other] { $touches } tocchi delle pareti
}
maze-time-up = Il tempo è scaduto — buon impegno
drinking-reach-glass = Raggiungi il bicchiere e tienilo
drinking-carry = Porta il bicchiere alla bocca — con delicatezza
drinking-drink = Tienilo lì e bevi
drinking-return-glass = Rimetti il bicchiere sul segno verde
drinking-return-rest = Riporta la mano a riposo
drinking-done = Bravo!
drinking-failed = Buon impegno — riproviamo
seconds-left = { $seconds } s
drinking-score = Punteggio { $score } % — { $kept } % dell'acqua conservata
wiping-wipe = Pulisci il tavolo
wiping-pressure = Pressione { $force } N — { $cue }
wiping-press-gently = premi più delicatamente
wiping-press-harder = premi un po' di più
wiping-good-pressure = pressione giusta
wiping-spotless = Pulitissimo! Punteggio { $score } %
wiping-partly = { $cleaned } di { $total } macchie pulite — buon impegno
block-push = Spingi il blocco fino alla linea verde
block-return = Bravo. Ora riporta indietro la gamba
block-done = Finito: { $reached } di { $total } spinte sulla linea
gates-steer = Guida la barca attraverso la porta gialla con il polso
gates-done = Finito: { $passed } di { $total } porte
bricks-catch = Prendi la palla con il piede. Mattoni rimasti: { $left }
bricks-done = Finito: { $broken } di { $total } mattoni
teach-rest = Insegnamento: porta il braccio nella posizione di riposo e segnala
teach-via = Insegnamento: muovi il braccio e segna ogni punto di passaggio ({ $marked } segnati)
teach-done = Percorso insegnato: { $points } punti
get-ready = Preparati
done-of = Fatto — { $done } di { $total }
rest-seconds = Riposo — { $seconds } s
isotonic-push-out = Spingi in fuori contro { $load } N — { $current } di { $total }
isotonic-come-back = Torna indietro contro { $load } N — { $current } di { $total }
path-approach = Verso la partenza
path-passive = Rilassati, il robot muove il tuo braccio
path-assisted = Muoviti insieme al robot
path-active = Segui la palla
path-progress = { $current } di { $total } — resistenza { $force } N
path-rest = Riposo
path-break = Pausa — { $seconds } s
isometric-ready = Preparati a spingere
isometric-push = Spingi e mantieni
isometric-progress = Forza { $force } di { $target } N — mantenuta { $held } di { $hold } s
isometric-done = Fatto — mantenute { $held } di { $total }
isokinetic-push-out = Spingi in fuori
isokinetic-pull-back = Tira indietro
isokinetic-progress = Forza { $force } N — si muove sopra { $threshold } N ({ $current } di { $total })
isokinetic-relax = Rilassati, si torna indietro ({ $current } di { $total })
diagnostics-range = Muoviti il più lontano possibile in ogni direzione — { $seconds } s
diagnostics-rest = Riposo — poi spingi { $direction }
diagnostics-push = Spingi { $direction } più forte che puoi — { $force } N
diagnostics-done = Misurato — grazie
direction-right = verso destra
direction-left = verso sinistra
direction-forward = in avanti
direction-back = indietro verso di te
direction-up = verso l'alto
direction-down = verso il basso
plan-cycle = Ciclo { $current } di { $total } — mancano { $left }
plan-complete = Seduta completata — bravo
plan-cycles = { $done } di { $total } cicli
plan-rest = Riposo — { $left }
plan-next = Prossimo: { $game }

## I giochi per nome, quando si dice al paziente che cosa viene dopo

game-clock = l'orologio
game-circle = il cerchio
game-maze = il labirinto
game-drinking = bere da un bicchiere
game-wiping = pulire il tavolo
game-isometric = spingere e mantenere
game-isokinetic = spingere a velocità costante
game-isotonic = spingere contro un carico
game-path = il percorso guidato
game-teach = insegnare un percorso
game-diagnostics = misurare il tuo braccio
game-plan = la seduta di oggi
game-block = spingere il blocco
game-bricks = i mattoni
game-gates = la barca e le porte

## L'assistente virtuale

assistant-onboarding = Benvenuto! Questo robot ti aiuta a esercitare il braccio. Tieni la maniglia e segui lo schermo. Puoi fermarti in qualsiasi momento: il robot si ferma quando lasci la presa o quando si preme il pulsante rosso.
rules-clock = Porta la palla sul bersaglio giallo, poi di nuovo al centro. Il robot ti aiuta se serve.
rules-circle = Disegna il cerchio con la mano, girando nel verso indicato dalla freccia.
rules-maze = Trova l'uscita del labirinto. Sentirai le pareti.
rules-drinking = Prendi il bicchiere, portalo alla bocca e rimettilo sul tavolo, piano perché non si versi nulla.
rules-wiping = Pulisci il tavolo: premi un poco verso il basso e passa sulle macchie.
rules-isometric = Spingi contro la maniglia finché la barra raggiunge la linea, e mantienila lì.
rules-isokinetic = Spingi, e la maniglia si muove a velocità costante. Continua a spingere perché si muova.
rules-isotonic = Spingi la maniglia fino in fondo contro il carico, poi riportala indietro lentamente.
rules-path = Rilassati e lascia che il robot guidi il braccio lungo il percorso. Muoviti con lui quando puoi.
rules-teach = Il terapista muoverà il tuo braccio. Rilassati.
rules-diagnostics = Prima muoviti il più lontano possibile in ogni direzione, poi spingi più forte che puoi dove indica lo schermo.
rules-plan = La seduta di oggi ha diverse parti con pause in mezzo. Lo schermo mostra che cosa viene dopo.
rules-block = Spingi il blocco con il piede finché si ferma sulla linea verde.
rules-bricks = Muovi il piede per prendere la palla con la racchetta e rompere tutti i mattoni.
rules-gates = Piega il polso per guidare la barca attraverso ogni porta gialla.
assistant-quicker = Più veloce di prima: { $seconds } s. Bravo!
assistant-best = Il tuo migliore di oggi: { $score } %!
assistant-part-done = Questa parte è finita. Riposa un momento.
assistant-all-done = Finito: tutti i { $total } fatti. Bravo!
assistant-some-done = Finito: { $reached } di { $total } fatti. Grazie!
assistant-idle-alert = Il paziente non si muove né spinge da { $seconds } s: controllate, per favore
