-- The patient's language (a BCP 47 code the app has texts in: en, it): the patient's screen and
-- the assistant's voice speak it in the patient's sessions. NULL: the console's choice.

ALTER TABLE patient ADD COLUMN language TEXT;
