## I referti del terapista (PDF e HTML): `rehab report`, «Scrivi referto» della console.
## I file CSV accanto restano in inglese con il punto decimale: sono dati per gli script.

report-page = { $footer } — pagina { $page } di { $pages }
report-unknown-date = data sconosciuta
report-of = { $done } su { $total }
report-none = –

## Il referto di una seduta

report-session-title = Referto della seduta — paziente { $patient }
report-session-summary = { $date }, gioco { $game } sul dispositivo { $profile }, { $seconds } s ({ $minutes } min); braccio { $side }
report-session-footer = { $title }, { $date }; rehab { $version }
report-cut = La registrazione è troncata: { $why }
report-no-reaches = Indicatori per raggiungimento: { $why }.
report-emg-failed = Attività muscolare (EMG): { $why }.
report-reaches = { $outward ->
    [one] { $outward } raggiungimento verso l'esterno
   *[other] { $outward } raggiungimenti verso l'esterno
}, { $reached ->
    [one] { $reached } ha raggiunto il bersaglio
   *[other] { $reached } hanno raggiunto il bersaglio
}
report-desired-path = traiettoria desiderata
report-hand-paths = Traiettorie della mano (vista dall'alto)
report-hand-paths-title = Traiettorie della mano sulle traiettorie desiderate
report-x-right = x (m), + alla destra del paziente
report-y-forward = y (m), + in avanti
report-direction-count = { $direction } (n = { $n })
report-velocity-heading = Profili di velocità, medi per direzione
report-velocity-title = Velocità della mano nel raggiungimento (dal bersaglio mostrato a raggiunto)
report-normalised-time = tempo normalizzato (0 = bersaglio mostrato, 1 = raggiunto)
report-speed-axis = velocità (m/s)
report-toward = verso
report-reached = raggiunti
report-column-time = tempo s
report-column-aim = mira °
report-column-nmd = NMD
report-column-speed-metric = vel. m.
report-column-peaks = picchi
report-column-sparc = SPARC
report-column-path-ratio = rapp. traiett.
report-indicators-heading = Indicatori per direzione (medie dei raggiungimenti verso l'esterno)
report-indicators-legend = tempo: da bersaglio mostrato a raggiunto, s; mira: angolo di mira, °; NMD: deviazione media normalizzata; vel. m.: velocità media/di picco; picchi: picchi di velocità; rapp. traiett.: rapporto tra lunghezza effettiva e rettilinea
report-hand-path = Traiettoria della mano (vista dall'alto)
report-hand-path-title = Traiettoria della mano nella seduta
report-hand = mano
report-force-heading = Forza di interazione
report-force-title = Forza applicata dal paziente sull'impugnatura
report-time-axis = tempo (s)
report-force-axis = forza (N)
report-measure = misura
report-unit = unità
report-count = numero
report-mean = media
report-min = min
report-max = max
report-first = prima
report-last = ultima
report-measurements-heading = Misure dell'esercizio
report-muscle = muscolo
report-rms = RMS µV
report-normalised-to = normalizzato a
report-mean-activation = attivazione media
report-peak-activation = attivazione di picco
report-active-seconds = attivo s
report-median-frequency = frequenza mediana Hz
report-fatigue-index = indice di fatica Hz/s
report-mvc = MVC { $microvolts } µV
report-session-peak = picco della seduta
report-emg-heading = Attività muscolare (EMG di superficie)
report-emg-note = { $seconds } s a { $rate } Hz; { $missing } scansioni mancanti. Attivazione: l'inviluppo (rettificato, passa-basso a 10 Hz) sulla MVC del muscolo dove è stata misurata, altrimenti sul picco della seduta. Frequenza mediana e indice di fatica sulle finestre di 1 s con un'attivazione media di almeno { $active }. Indice di co-contrazione: { $pairs }.
report-no-pair = nessuna coppia di antagonisti
report-joint = articolazione
report-from-degrees = da °
report-to-degrees = a °
report-range-of-motion = escursione articolare
report-of-anatomical = { $percent } % della sua escursione anatomica
report-joints-heading = Le articolazioni del braccio
report-joint-still = un'articolazione non si muove
report-joints-note-measured = Il braccio ricostruito dalla mano e dall'accelerometro sul braccio ({ $samples } campioni; 004 cap. 4). Coordinazione interarticolare (r di Pearson degli angoli): { $pairs }. Manipolabilità media della mano: w1 { $w1 } m³, w2 { $w2 } (0 isotropa, 1 singolare). Escursioni anatomiche: norme AAOS.
report-joints-note-estimated = Il braccio ricostruito dalla mano (nessun accelerometro: gomito stimato, angoli approssimati) ({ $samples } campioni; 004 cap. 4). Coordinazione interarticolare (r di Pearson degli angoli): { $pairs }. Manipolabilità media della mano: w1 { $w1 } m³, w2 { $w2 } (0 isotropa, 1 singolare). Escursioni anatomiche: norme AAOS.

## Il referto di un periodo

report-period-title = Referto dei progressi — paziente { $patient }
report-period-footer = { $title }, dal { $from } al { $to }; rehab { $version }
report-period-footer-blinded = { $title }, dal { $from } al { $to } (in cieco); rehab { $version }
report-unusable = Registrazioni non utilizzabili: { $list }.
report-period = Periodo dal { $from } al { $to }
report-patient = Lato colpito { $side }; ictus { $stroke }; ricovero { $admitted }
report-patient-group = Lato colpito { $side }; ictus { $stroke }; ricovero { $admitted }; gruppo di studio { $group }
report-adherence-heading = Aderenza
report-adherence = sedute completate: { $completed } su { $planned } previste ({ $ratio }); iniziate: { $started }; { $minutes } minuti attivi
report-no-prescription = nessuna prescrizione nel periodo
report-date = data
report-game = gioco
report-status = esito
report-active-minutes = min attivi
report-cycles = cicli
report-status-running = in corso
report-status-completed = completata
report-status-stopped = interrotta
report-status-failed = non riuscita
report-sessions-heading = Sedute
report-no-sessions = Nessuna seduta nel periodo.
report-trends-heading = Indicatori del movimento nelle sedute
report-per-direction = { $indicator } per direzione
report-session-axis = seduta (nel periodo)
report-indicator = indicatore
report-change = variazione
report-beyond-mdc = oltre la MDC
report-trend-time = tempo al bersaglio (s)
report-trend-path-ratio = rapporto di lunghezza della traiettoria
report-trend-speed-metric = metrica di velocità
report-trend-peak-speed = velocità di picco (m/s)
report-yes = sì
report-no = no
report-one-session = una seduta
report-no-mdc = MDC non nota
report-mdc-note = MDC: la minima variazione rilevabile (studio Armeo, 42,6 % per tempo, traiettoria e velocità; configurabile per laboratorio).
report-sessions = sedute
report-emg-trends-heading = Attività muscolare nelle sedute (EMG)
report-emg-trends-note = Attivazione: l'inviluppo sulla MVC del muscolo (o sul picco della seduta); frequenza mediana in Hz; indice di fatica in Hz/s; indice di co-contrazione dei muscoli antagonisti. Per questi non è nota una minima variazione rilevabile.
report-joint-trends-heading = Le articolazioni del braccio nelle sedute
report-joint-trends-note = Escursione articolare: la frazione dell'escursione anatomica dell'articolazione (AAOS) usata; coordinazione: r di Pearson degli angoli di due articolazioni (004); manipolabilità w1 in m³, w2 da 0 (isotropa) a 1 (singolare). Per questi non è nota una minima variazione rilevabile.
report-latest-session = Ultima seduta ({ $date })
report-diagnostics-heading = Diagnostica: escursione e forza massima
report-no-diagnostics = Nessuna diagnostica nel periodo.
report-axis = asse
report-range-m = escursione (m)
report-force-positive = forza + (N)
report-force-negative = forza − (N)
report-diagnostic-change = { $axis }: escursione { $range }, forza + { $push }, forza − { $pull } dalla prima misura
report-axis-named = asse { $axis }
report-rom-title = Escursione attiva per misura
report-measurement-axis = misura (nel periodo)
report-rom-axis = escursione (m)
report-scales-heading = Scale cliniche
report-no-assessments = Nessuna valutazione nel periodo.
report-vas-pain = VAS dolore

## Le parole dentro i nomi degli indicatori

report-term-shoulder-abduction = abduzione della spalla
report-term-shoulder-flexion = flessione della spalla
report-term-shoulder-rotation = rotazione della spalla
report-term-elbow-flexion = flessione del gomito
report-term-forearm-pronation = pronazione dell'avambraccio
report-term-wrist-deviation = deviazione del polso
report-term-wrist-flexion = flessione del polso
report-term-rom = escursione articolare
report-term-coordination = coordinazione
report-term-manipulability-w1 = manipolabilità w1
report-term-manipulability-w2 = manipolabilità w2
report-term-mean-activation = attivazione media
report-term-median-frequency-hz = frequenza mediana Hz
report-term-fatigue-index-hz-per-s = indice di fatica Hz/s
report-term-co-contraction = co-contrazione

## Le direzioni dell'orologio

report-compass-n = N
report-compass-ne = NE
report-compass-e = E
report-compass-se = SE
report-compass-s = S
report-compass-sw = SO
report-compass-w = O
report-compass-nw = NO
report-compass-centre = centro
