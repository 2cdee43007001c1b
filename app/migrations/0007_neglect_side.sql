-- The patient's neglected side (003 §1.3), if any: the patient view puts an arrow at that edge of
-- the screen towards a target there, and plays the target's cue from that side. NULL: none.

ALTER TABLE patient ADD COLUMN neglect_side TEXT CHECK (neglect_side IN ('left', 'right'));
