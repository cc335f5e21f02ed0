-- PlatoonLab schema, version 7: the surrogate safety measures of every
-- iteration and crash (docs/model.md section 7b; simcore/record_schema.h).
-- Rows stored before this version keep NULL in them: those studies ran before
-- the measures existed, and read back with the columns empty (null), which
-- summary/2 reports as "not recorded". Their earlier columns are untouched.
ALTER TABLE iterations ADD COLUMN tet_s REAL;          -- [s] NULL: not recorded
ALTER TABLE iterations ADD COLUMN tit_s2 REAL;         -- [s^2]
ALTER TABLE iterations ADD COLUMN drac_max_mps2 REAL;  -- [m/s^2]
ALTER TABLE iterations ADD COLUMN mttc_min_s REAL;     -- [s] NULL: none, or not recorded
ALTER TABLE crashes ADD COLUMN delta_v_front_mps REAL; -- [m/s] NULL: not recorded
ALTER TABLE crashes ADD COLUMN delta_v_rear_mps REAL;  -- [m/s]
ALTER TABLE crashes ADD COLUMN injury_risk REAL;       -- [-]
