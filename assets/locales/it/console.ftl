# La console del terapista. Ogni messaggio ha il suo gemello nelle altre lingue (altrimenti un
# test fallisce). I nomi tecnici che il terapista scrive o legge nei file (il nome di un profilo,
# il file di un preset) si mostrano come sono.

## Le sezioni della console

console-title = Console del terapista
console-language = Lingua della console
console-patients = Pazienti
console-sound = Suoni e attenzione
console-patient-screen = Schermo del paziente
console-events = Eventi
console-own-window = Console in una finestra a parte (F4)
console-beside-game = Di nuovo accanto al gioco (F4)
console-assistant-alert = Assistente: { $alert }
console-acknowledge = Preso atto

## Il dispositivo

device-line = Dispositivo { $id } ({ $profile })
device-line-simulated = Dispositivo { $id } ({ $profile }, simulato)
device-safety = Sicurezza: { $state } — { $what }
device-no-data = Nessun dato dal dispositivo: controlla che sia acceso e collegato, poi Ripristina
device-running = In funzione
device-idle = Inattivo: premi Ripristina per armarlo
device-stopped = Fermo ({ $cause }): metti il paziente in sicurezza, poi Ripristina per continuare
device-waiting = In attesa del dispositivo
device-not-secured = Non protetto: il dispositivo ascolta su { $endpoint } senza TLS (--insecure-network); chiunque su quella rete può comandarlo
device-emergency-stop = Arresto di emergenza
device-reset = Ripristina
safety-unknown = sconosciuto
simulator-profile = Profilo
simulator-virtual-patient = Paziente virtuale
simulator-apply = Applica
simulator-plays = Gioca il paziente virtuale (spento: trascina con il mouse)

## L'esercizio

exercise-choice = Esercizio
exercise-difficulty = Difficoltà
difficulty-easy = Facile
difficulty-medium = Media
difficulty-hard = Difficile
difficulty-sets = { $level } imposta { $what }
exercise-cannot-start = Impossibile avviare: { $why }
exercise-start = Avvia
exercise-pause = Pausa
exercise-resume = Riprendi
exercise-stop = Ferma
group-task = Compito
group-help = Aiuto dal robot
group-feel = Sensazione
group-safety = Sicurezza
group-advanced = Avanzate
parameter-range = tra { $low } e { $high }
parameter-refused = { $label } deve essere { $range } (impostato { $value })
group-advanced-locked = Avanzate (bloccate durante la seduta)

## I preset

preset-save = Salva preset
preset-rename = Rinomina
preset-duplicate = Duplica
preset-delete = Elimina
preset-really-delete = Eliminare davvero?
preset-name = Nome del preset
preset-only-for = solo per { $patient }
preset-folder = I preset vanno in { $folder }

## Suoni e schermo del paziente

sound-mute = Muto
sound-volume = Volume
sound-rhythm = Ritmo: un battito regolare, più forte all'inizio e alla fine di ogni esercizio
sound-neglected-side = Lato trascurato:
screen-language = Lingua (schermo e voce)
screen-text-size = Dimensione del testo:
screen-text-normal = normale
screen-text-large = grande
screen-text-larger = più grande
screen-high-contrast = Contrasto elevato (bianco e giallo su nero)

## I grafici

plot-smoothed = Filtrato per la lettura (passa-basso { $hz } Hz; registrato grezzo)
plot-freeze = Blocca
plot-frozen = Bloccato: dal vivo
plot-freeze-hint = Ferma le tracce per ingrandire e scorrere indietro
plot-position = Posizione
plot-velocity = Velocità
plot-measured-force = Forza misurata
plot-coupling-force = Forza di accoppiamento
plot-reference = riferimento
plot-time = tempo, s

## Le cartelle dei pazienti

patients-neglect = Lato trascurato (freccia e segnale verso di esso):
patients-language = Lingua (schermo e voce):
patients-the-consoles = quella della console
patients-program = Programma di terapia
patients-new-assessment = Nuova valutazione
patients-in-use = Le sedute sono registrate per questo paziente
patients-use = Usa per le sedute
patients-register-heading = Registra un paziente
patients-search = Cerca
patients-none-match = nessun paziente corrisponde
patients-date = Data (AAAA-MM-GG)
patients-notes = Note
patients-save-assessment = Salva la valutazione
patients-assessment-saved = valutazione salvata
patients-not-saved = non salvata: { $why }
patients-pseudonym = Identificativo pseudonimo
patients-affected-side = Lato colpito
patients-neglected-side = Lato trascurato
patients-language-short = Lingua
patients-upper-arm = Braccio, m
patients-forearm = Avambraccio, m
patients-hand = Mano, m
patients-stroke-date = Data dell'ictus (AAAA-MM-GG)
patients-admission-date = Data del ricovero
patients-study-group = Gruppo di studio
patients-register = Registra
patients-registered = registrato { $patient }
patients-not-registered = non registrato: { $why }
patients-heading = Paziente { $patient }
patients-body = lato colpito { $side }; braccio { $upper } m, avambraccio { $forearm } m, mano { $hand } m
patients-neglected = lato trascurato: { $side }
patients-no-neglect = nessuna negligenza registrata
patients-dates = ictus { $stroke }, ricovero { $admitted }
patients-dates-group = ictus { $stroke }, ricovero { $admitted }; gruppo di studio { $group }
patients-progress = Diagnostica, ultima (variazione dalla prima):
patients-progress-line = { $axis }: escursione { $range } ({ $range_change }), forza + { $push } N ({ $push_change }), − { $pull } N ({ $pull_change })
patients-no-assessments = ancora nessuna valutazione
patients-fim = FIM { $total } (motorio { $motor })
side-none = nessuno
side-left = sinistro
side-right = destro

## Il programma di terapia del paziente

program-diagnostics = Diagnostica
program-measure = Misura escursione e forza
program-taught-paths = Percorsi insegnati
program-path-line = { $name } ({ $points } punti di passaggio)
program-replay-passively = Ripeti { $name } in modo passivo
program-teach-new = Insegna un nuovo percorso
program-teaching = Insegnamento: muovi l'arto e segna ogni punto di passaggio (tasto M); { $marked } segnati
program-mark-via-point = Segna il punto di passaggio
program-finish-teaching = Termina l'insegnamento
program-cancel-teaching = Annulla l'insegnamento
program-path-taught = Percorso insegnato: { $points } punti di passaggio
program-path-name = Nome del percorso
program-save-path = Salva il percorso
program-prescriptions = Prescrizioni
program-no-prescriptions = ancora nessuna prescrizione
program-start = Avvia { $name }
program-end = Termina
program-new-prescription = Nuova prescrizione
program-sessions = Sedute
program-adherence = ultime 4 settimane: { $completed } di { $planned } sedute previste completate, { $minutes } minuti attivi
program-adherence-ratio = ultime 4 settimane: { $completed } di { $planned } sedute previste completate ({ $percent } %), { $minutes } minuti attivi
program-running = in corso
program-completed = completata
program-stopped-early = interrotta prima
program-failed = FALLITA ({ $why })
program-no-reason = nessun motivo registrato
program-session-line = { $started } { $game }: { $status }, { $minutes } min attivi, { $done } di { $planned } cicli
program-report = Relazione
program-from = Dal
program-to = Al
program-blinded = In cieco (nasconde il gruppo di studio)
program-write-report = Scrivi la relazione
program-open-report = Apri la relazione
program-name = Nome
program-sessions-per-week = Sedute a settimana
program-first-day = Primo giorno
program-last-day = Ultimo giorno (vuoto: aperto)
program-cycles = Cicli
program-exercise-time = Tempo di esercizio per ciclo, s
program-rest-time = Riposo per ciclo, s
program-repetitions = Ripetizioni per ciclo (0: quelle dell'esercizio)
program-exercises-ticked = Esercizi, nell'ordine in cui sono spuntati:
program-prescribe = Prescrivi
program-prescription = { $name }: { $cycles } × ({ $exercise } s + { $rest } s di riposo) di { $exercises }; { $per-week } a settimana dal { $from }
program-prescription-until = { $name }: { $cycles } × ({ $exercise } s + { $rest } s di riposo) di { $exercises }; { $per-week } a settimana dal { $from } al { $to }
program-ended = terminata

## La vista del reparto e la riga del reparto nella console

ward-heading = Reparto — { $stations } postazioni
ward-linked = collegato al router del reparto
ward-not-linked = NON collegato al router del reparto
ward-stop-all = FERMA TUTTI I ROBOT
ward-live = { $station } — dal vivo
ward-close = Chiudi
ward-confirm = { $verb } la seduta a { $station }?
ward-station-stop-wins = Lo STOP della postazione vince sempre.
ward-yes = Sì, { $verb }
ward-cancel = Annulla
ward-nothing-sent = non collegato a un reparto: nulla inviato
ward-stop-sent = STOP inviato a { $station }
ward-stop-all-sent = STOP inviato a tutti i robot del reparto
ward-asked = { $verb } chiesto a { $station }
ward-failed = { $what } FALLITO: { $why }
ward-alarm-spoken = Postazione { $station }: { $what }
ward-needs-you = ha bisogno di te
ward-start = Avvia
ward-pause = Pausa
ward-resume = Riprendi
ward-end = Termina
ward-start-lower = avvia
ward-pause-lower = metti in pausa
ward-resume-lower = riprendi
ward-end-lower = termina
ward-close-live = Chiudi la vista dal vivo
ward-open-live = Grafici ed eventi dal vivo
ward-robot = robot: { $state }
ward-robot-cause = robot: { $state } — { $cause }
ward-no-app = nessuna app collegata
ward-not-heard = non ancora sentito
ward-last-heard = sentito l'ultima volta { $seconds } s fa
ward-stop-station = STOP { $station }
ward-action-station = { $verb } { $station }
ward-waiting-state = in attesa dello stato della postazione…
ward-position = Posizione [{ $unit }]
ward-force = Forza della persona [{ $unit }]
ward-events = Eventi
ward-no-events = nessuno da quando la vista è aperta
ward-patient = paziente { $patient }
ward-no-exercise = nessun esercizio in corso
ward-exercise-line = { $exercise } — { $activity } — { $minutes } min { $seconds } s
ward-patient-idle = il paziente non si muove da un po'
ward-line-not-linked = Reparto: NON collegato al router
ward-line-all-well = Reparto: { $stations } postazioni, tutto bene
ward-line-attention = Reparto: { $stations } postazioni, { $needing ->
    [one] 1 richiede attenzione
   *[other] { $needing } richiedono attenzione
}
ward-close-window = Chiudi il reparto (F3)
ward-open-window = Vista del reparto (F3)
attention-fault = GUASTO
attention-stopped = fermo
attention-unreachable = non raggiungibile
attention-idle = paziente inattivo
attention-playing = in gioco
attention-ready = pronto

## Il registro degli eventi della console

log-recorded-for = Le sessioni ora sono registrate per il paziente { $patient }
log-reset-arming = Reset; attivazione in corso
log-preset-saved = Preset salvato in { $file }
log-preset-not-saved = Preset non salvato: { $error }
log-cannot-start = Impossibile avviare: { $error }
log-exercise-started = Esercizio avviato
log-assistant-alert = AVVISO DELL'ASSISTENTE: { $alert }
log-assistant = Assistente: { $words }
log-speech-failed = Voce ({ $program }): { $error }
log-safety = Sicurezza: { $state } ({ $cause })
log-device-refused = Il dispositivo ha rifiutato { $key }: { $reason }
log-via-point-button = Punto di passaggio segnato dal pulsante del dispositivo
log-no-preset = Nessun preset di esercizio chiamato { $name }
log-recording-to = Registrazione in { $file }
log-not-recorded = NON REGISTRATA: { $error }
log-not-recorded-queue = NON REGISTRATA: la coda dei comandi del thread aptico è piena
device-arm-measured = Braccio: ricostruito dalla mano e dall'accelerometro sul braccio
device-arm-estimated = Braccio: nessun accelerometro, gomito stimato il più in basso che la mano consente (angoli articolari approssimati)
device-loop-stats = Ciclo del dispositivo { $rate } Hz: p99 ritardo { $p99 } µs, max { $max } µs, superamenti { $overruns }, scarti { $drops }
haptic-thread-stats = Thread aptico { $ticks } cicli: superamenti { $overruns }, ritardo max { $late } µs, lavoro { $work } µs

## L'esito delle azioni del programma

outcome-prescribed = Prescritto { $name }
outcome-not-prescribed = Non prescritto: { $error }
outcome-path-saved = Percorso { $name } salvato
outcome-path-not-saved = Percorso non salvato: { $error }
outcome-report-written = Referto scritto in { $file }
outcome-no-report = Nessun referto: { $error }
outcome-cannot-open = Impossibile aprire { $file }: { $error }
outcome-session-not-recorded = Sessione non nelle cartelle: { $error }
outcome-diagnostics-stored = Diagnostica salvata
outcome-session-not-written = Sessione non scritta: { $error }
outcome-records-unavailable = Cartelle non disponibili: { $error }
