-- A database written by platoonlab before migration 0007 (schema version 5:
-- run --algorithms SD,DB --mpr 0,1 --iterations 4 --seed 7 --threads 1 --db),
-- as sqlite3's .dump; its summary/1 as written then is records_v5_summary.json.
PRAGMA foreign_keys=OFF;
BEGIN TRANSACTION;
CREATE TABLE studies (
  id               INTEGER PRIMARY KEY,
  name             TEXT    NOT NULL DEFAULT '',
  owner            TEXT    NOT NULL DEFAULT '',
  status           TEXT    NOT NULL DEFAULT 'accepted'
                   CHECK (status IN ('accepted', 'running', 'successful', 'failed', 'dismissed')),
  seed             INTEGER NOT NULL,
  algorithms_json  TEXT    NOT NULL,            -- ["SD","DB"]
  mprs_json        TEXT    NOT NULL,            -- [0,0.1,...]
  iterations       INTEGER NOT NULL,            -- per (algorithm, MPR) point
  config_json      TEXT    NOT NULL,            -- every resolved model parameter
  iterations_done  INTEGER NOT NULL DEFAULT 0,
  created_at       TEXT    NOT NULL,            -- RFC 3339, UTC
  started_at       TEXT,
  finished_at      TEXT,
  error            TEXT
, iterations_total INTEGER NOT NULL DEFAULT 0);
INSERT INTO studies VALUES(1,'','cli','successful',7,'["SD","DB"]','[0.0,1.0]',4,'{"platoon.n_vehicles":11,"platoon.v0_kmh.min":100.0,"platoon.v0_kmh.max":110.0,"platoon.headway.mean":2.0,"platoon.headway.sd":0.3,"platoon.headway.min":0.3,"platoon.headway.max":6.0,"platoon.headway_mode":"time","vehicle.mass_kg.min":900.0,"vehicle.mass_kg.max":2500.0,"vehicle.length_base_m":3.5,"vehicle.length_span_m":2.0,"vehicle.max_decel_mps2.mean":5.5,"vehicle.max_decel_mps2.sd":0.6,"vehicle.max_decel_mps2.min":1.0,"vehicle.max_decel_mps2.max":9.81,"hv.reaction_time_s.mean":1.1,"hv.reaction_time_s.sd":0.22,"hv.reaction_time_s.min":0.1,"hv.reaction_time_s.max":3.0,"hv.sensitivity_per_s.mean":0.85,"hv.sensitivity_per_s.sd":0.2,"hv.sensitivity_per_s.min":0.05,"hv.sensitivity_per_s.max":3.0,"hv.brake_light_threshold_mps2":0.5,"hv.brake_lights":"commanded","hv.looming_threshold_radps":0.0,"hv.reaction":"onset","icv.comm_delay_steps":1,"time.dt_s":0.1,"time.t_max_s":60.0,"time.v_stop_mps":0.001,"kinematics.tau_s":0.5,"kinematics.a_max_mps2":2.0,"sd.time_headway_s":1.0,"sd.eps_m":1.0,"smc.c":0.7,"smc.omega_n_radps":0.8,"smc.xi":1.0,"tked.horizon_s":2.0,"tked.blocks":4,"tked.s_min_m":0.05,"tked.regularization":0.01,"tked.max_evaluations":200,"tked.xtol_rel":0.01,"tked.ftol_rel":0.0001,"tked.lbfgs_memory":10,"tked.algorithm":"lbfgs","tked.hv_prediction":"hv_model","crash.contact_gap_m":0.05,"crash.restitution":0.0,"stats.energy_bin_kj":20.0,"stats.energy_max_kj":600.0}',16,'2026-12-17T09:20:41Z','2026-12-17T09:20:41Z','2026-12-17T09:20:41Z',NULL,16);
CREATE TABLE iterations (
  study_id            INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  algorithm           TEXT    NOT NULL,
  mpr_index           INTEGER NOT NULL,         -- position in the study's MPR list
  iteration           INTEGER NOT NULL,         -- 0-based index within the point
  mpr                 REAL    NOT NULL,
  stream_seed         INTEGER NOT NULL,
  layout              TEXT    NOT NULL,         -- cars 2..n, H or I
  crashes             INTEGER NOT NULL,
  energy_loss_j       REAL    NOT NULL,
  min_gap_m           REAL    NOT NULL,
  min_ttc_s           REAL,                     -- NULL: no pair ever closed in
  steps               INTEGER NOT NULL,
  contacts            INTEGER NOT NULL,
  solver_solves       INTEGER NOT NULL DEFAULT 0,
  solver_fallbacks    INTEGER NOT NULL DEFAULT 0,
  solver_evaluations  INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY (study_id, algorithm, mpr_index, iteration)
) WITHOUT ROWID;
INSERT INTO iterations VALUES(1,'DB',0,0,0.0,7848113933412634423,'HHHHHHHHHH',1,509.76264780132140687,0.049999999999993605115,0.07575151928594277273,363,126,0,0,0);
INSERT INTO iterations VALUES(1,'DB',0,1,0.0,5554987364492603078,'HHHHHHHHHH',2,13762.125615051421846,0.049999999999993605115,0.03393398964270322865,258,2,0,0,0);
INSERT INTO iterations VALUES(1,'DB',0,2,0.0,3788527925172660362,'HHHHHHHHHH',1,8812.1357575424281091,0.04999999999999094058,0.021982416857545910432,227,18,0,0,0);
INSERT INTO iterations VALUES(1,'DB',0,3,0.0,7767271716630632912,'HHHHHHHHHH',2,40854.96006806733203,0.049999999999997157829,0.020417325502836907585,260,59,0,0,0);
INSERT INTO iterations VALUES(1,'DB',1,0,1.0,7848113933412634423,'IIIIIIIIII',0,0.0,36.295423608502254352,9.1672128824511922573,72,0,0,0,0);
INSERT INTO iterations VALUES(1,'DB',1,1,1.0,5554987364492603078,'IIIIIIIIII',0,0.0,37.609763790785294191,7.0795655349576787074,71,0,0,0,0);
INSERT INTO iterations VALUES(1,'DB',1,2,1.0,3788527925172660362,'IIIIIIIIII',0,0.0,31.980796819511692063,6.8841617920337903058,68,0,0,0,0);
INSERT INTO iterations VALUES(1,'DB',1,3,1.0,7767271716630632912,'IIIIIIIIII',0,0.0,37.176860851321237078,12.298295640873099898,68,0,0,0,0);
INSERT INTO iterations VALUES(1,'SD',0,0,0.0,7848113933412634423,'HHHHHHHHHH',1,509.76264780132140687,0.049999999999993605115,0.07575151928594277273,363,126,0,0,0);
INSERT INTO iterations VALUES(1,'SD',0,1,0.0,5554987364492603078,'HHHHHHHHHH',2,13762.125615051421846,0.049999999999993605115,0.03393398964270322865,258,2,0,0,0);
INSERT INTO iterations VALUES(1,'SD',0,2,0.0,3788527925172660362,'HHHHHHHHHH',1,8812.1357575424281091,0.04999999999999094058,0.021982416857545910432,227,18,0,0,0);
INSERT INTO iterations VALUES(1,'SD',0,3,0.0,7767271716630632912,'HHHHHHHHHH',2,40854.96006806733203,0.049999999999997157829,0.020417325502836907585,260,59,0,0,0);
INSERT INTO iterations VALUES(1,'SD',1,0,1.0,7848113933412634423,'IIIIIIIIII',0,0.0,1.0000000158592410315,2.6092407079280151016,600,0,0,0,0);
INSERT INTO iterations VALUES(1,'SD',1,1,1.0,5554987364492603078,'IIIIIIIIII',0,0.0,1.0000000146055150196,2.5393338568555687828,600,0,0,0,0);
INSERT INTO iterations VALUES(1,'SD',1,2,1.0,3788527925172660362,'IIIIIIIIII',0,0.0,1.0000000122550085634,2.4689048913289850517,600,0,0,0,0);
INSERT INTO iterations VALUES(1,'SD',1,3,1.0,7767271716630632912,'IIIIIIIIII',0,0.0,1.0000000148603351846,2.6481881372516000716,600,0,0,0,0);
CREATE TABLE crashes (
  study_id          INTEGER NOT NULL,
  algorithm         TEXT    NOT NULL,
  mpr_index         INTEGER NOT NULL,
  iteration         INTEGER NOT NULL,
  car               INTEGER NOT NULL,           -- striking car i: pair (i-1, i)
  time_s            REAL    NOT NULL,
  impact_speed_mps  REAL    NOT NULL,
  energy_loss_j     REAL    NOT NULL,
  striker_type      TEXT    NOT NULL,
  struck_type       TEXT    NOT NULL,
  PRIMARY KEY (study_id, algorithm, mpr_index, iteration, car),
  FOREIGN KEY (study_id, algorithm, mpr_index, iteration)
    REFERENCES iterations(study_id, algorithm, mpr_index, iteration) ON DELETE CASCADE
) WITHOUT ROWID;
INSERT INTO crashes VALUES(1,'DB',0,0,5,15.200000000000001065,1.0267977708997124697,509.76264780132140687,'HV','HV');
INSERT INTO crashes VALUES(1,'DB',0,1,2,7.3000000000000007105,4.8678535953022743498,11414.018872149776143,'HV','leader');
INSERT INTO crashes VALUES(1,'DB',0,1,10,19.400000000000002131,2.0408287656016388389,2348.1067429016457025,'HV','HV');
INSERT INTO crashes VALUES(1,'DB',0,2,2,6.9000000000000003552,4.6713317743706239681,8812.1357575424281091,'HV','leader');
INSERT INTO crashes VALUES(1,'DB',0,3,7,13.400000000000000354,6.2171357750633831074,18201.036053845804417,'HV','HV');
INSERT INTO crashes VALUES(1,'DB',0,3,9,16.100000000000001421,7.4533804579738927031,22653.924014221523976,'HV','HV');
INSERT INTO crashes VALUES(1,'SD',0,0,5,15.200000000000001065,1.0267977708997124697,509.76264780132140687,'HV','HV');
INSERT INTO crashes VALUES(1,'SD',0,1,2,7.3000000000000007105,4.8678535953022743498,11414.018872149776143,'HV','leader');
INSERT INTO crashes VALUES(1,'SD',0,1,10,19.400000000000002131,2.0408287656016388389,2348.1067429016457025,'HV','HV');
INSERT INTO crashes VALUES(1,'SD',0,2,2,6.9000000000000003552,4.6713317743706239681,8812.1357575424281091,'HV','leader');
INSERT INTO crashes VALUES(1,'SD',0,3,7,13.400000000000000354,6.2171357750633831074,18201.036053845804417,'HV','HV');
INSERT INTO crashes VALUES(1,'SD',0,3,9,16.100000000000001421,7.4533804579738927031,22653.924014221523976,'HV','HV');
CREATE TABLE chunks (
  study_id         INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  point_index      INTEGER NOT NULL,            -- algorithm_index * n_mprs + mpr_index
  first_iteration  INTEGER NOT NULL,
  count            INTEGER NOT NULL CHECK (count > 0),
  committed_at     TEXT    NOT NULL,            -- RFC 3339, UTC
  PRIMARY KEY (study_id, point_index, first_iteration)
) WITHOUT ROWID;
INSERT INTO chunks VALUES(1,0,0,4,'2026-12-17T09:20:41Z');
INSERT INTO chunks VALUES(1,1,0,4,'2026-12-17T09:20:41Z');
INSERT INTO chunks VALUES(1,2,0,4,'2026-12-17T09:20:41Z');
INSERT INTO chunks VALUES(1,3,0,4,'2026-12-17T09:20:41Z');
CREATE TABLE tokens (
  id          INTEGER PRIMARY KEY,
  user        TEXT    NOT NULL,
  sha256_hex  TEXT    NOT NULL UNIQUE,
  admin       INTEGER NOT NULL DEFAULT 0 CHECK (admin IN (0, 1)),
  created_at  TEXT    NOT NULL,
  revoked_at  TEXT
);
CREATE TABLE idempotency_keys (
  owner         TEXT    NOT NULL,
  key           TEXT    NOT NULL,
  request_hash  TEXT    NOT NULL,
  study_id      INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  created_at    TEXT    NOT NULL,
  PRIMARY KEY (owner, key)
) WITHOUT ROWID;
CREATE TABLE chunk_attempts (
  study_id         INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  point_index      INTEGER NOT NULL,            -- algorithm_index * n_mprs + mpr_index
  first_iteration  INTEGER NOT NULL,
  attempts         INTEGER NOT NULL CHECK (attempts > 0),
  started_at       TEXT    NOT NULL,            -- RFC 3339, UTC: the latest attempt
  PRIMARY KEY (study_id, point_index, first_iteration)
) WITHOUT ROWID;
CREATE TABLE claims (
  study_id     INTEGER PRIMARY KEY REFERENCES studies(id) ON DELETE CASCADE,
  document     TEXT    NOT NULL,            -- the platoonlab.claims/1 JSON
  computed_at  TEXT    NOT NULL             -- RFC 3339, UTC
);
CREATE TABLE server_identity (
  id  TEXT NOT NULL
);
INSERT INTO server_identity VALUES('cb0eeff49772');
CREATE INDEX studies_by_status ON studies (status, id);
CREATE INDEX studies_by_owner ON studies (owner, id);
PRAGMA user_version = 5;
COMMIT;
