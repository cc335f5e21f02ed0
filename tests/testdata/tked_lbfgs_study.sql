-- A TKED study stored by platoonlab serve while tked.algorithm = lbfgs was the
-- default (the build before newton became it): POST /api/v1/studies with
-- Idempotency-Key: tked-before-newton and the body
-- {"algorithms":["TKED"],"mpr":[0.3,0.9],"iterations":6,"seed":7}, as sqlite3's
-- .dump. Its configuration names lbfgs; tests/server/stored_solver_test.cc
-- resumes it half done and replays its key.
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
, iterations_total INTEGER NOT NULL DEFAULT 0, stored_bytes INTEGER NOT NULL DEFAULT 0, purged_at TEXT, sweep_json TEXT NOT NULL DEFAULT '');
INSERT INTO studies VALUES(1,'','local','successful',7,'["TKED"]','[0.3,0.9]',6,'{"platoon.n_vehicles":11,"platoon.v0_kmh.min":100.0,"platoon.v0_kmh.max":110.0,"platoon.headway.mean":2.0,"platoon.headway.sd":0.3,"platoon.headway.min":0.3,"platoon.headway.max":6.0,"platoon.headway_mode":"time","vehicle.mass_kg.min":900.0,"vehicle.mass_kg.max":2500.0,"vehicle.length_base_m":3.5,"vehicle.length_span_m":2.0,"vehicle.max_decel_mps2.mean":5.5,"vehicle.max_decel_mps2.sd":0.6,"vehicle.max_decel_mps2.min":1.0,"vehicle.max_decel_mps2.max":9.81,"hv.reaction_time_s.mean":1.1,"hv.reaction_time_s.sd":0.22,"hv.reaction_time_s.min":0.1,"hv.reaction_time_s.max":3.0,"hv.sensitivity_per_s.mean":0.85,"hv.sensitivity_per_s.sd":0.2,"hv.sensitivity_per_s.min":0.05,"hv.sensitivity_per_s.max":3.0,"hv.brake_light_threshold_mps2":0.5,"hv.brake_lights":"commanded","hv.looming_threshold_radps":0.0,"hv.reaction":"onset","icv.comm_delay_steps":1,"time.dt_s":0.1,"time.t_max_s":60.0,"time.v_stop_mps":0.001,"kinematics.tau_s":0.5,"kinematics.a_max_mps2":2.0,"sd.time_headway_s":1.0,"sd.eps_m":1.0,"smc.c":0.7,"smc.omega_n_radps":0.8,"smc.xi":1.0,"tked.horizon_s":2.0,"tked.blocks":4,"tked.s_min_m":0.05,"tked.regularization":0.01,"tked.max_evaluations":200,"tked.xtol_rel":0.01,"tked.ftol_rel":0.0001,"tked.lbfgs_memory":10,"tked.algorithm":"lbfgs","tked.hv_prediction":"hv_model","crash.contact_gap_m":0.05,"crash.restitution":0.0,"stats.energy_bin_kj":20.0,"stats.energy_max_kj":600.0}',12,'2026-12-17T12:37:06Z','2026-12-17T12:37:06Z','2026-12-17T12:37:14Z',NULL,12,4728,NULL,'');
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
  solver_evaluations  INTEGER NOT NULL DEFAULT 0, tet_s REAL, tit_s2 REAL, drac_max_mps2 REAL, mttc_min_s REAL,
  PRIMARY KEY (study_id, algorithm, mpr_index, iteration)
) WITHOUT ROWID;
INSERT INTO iterations VALUES(1,'TKED',0,0,0.29999999999999998889,7848113933412634423,'HIIHHHHIHH',1,0.28173000811426618383,0.049999999999990052401,0.54790853187698207449,600,263,1155,0,9656,11.499999999999975131,12.655563227403526127,2.9252514610406312733,0.79133115573997636627);
INSERT INTO iterations VALUES(1,'TKED',0,1,0.29999999999999998889,5554987364492603078,'HHHHHIIIHH',4,11423.255461611473947,0.049999999999993605115,0.047260864064598000211,600,372,548,0,4142,15.899999999999959499,18.540889751921390882,56.182572359802584573,0.048230273971111105313);
INSERT INTO iterations VALUES(1,'TKED',0,2,0.29999999999999998889,3788527925172660362,'HHIHIHHHIH',1,8812.1357575424281091,0.04999999999999094058,0.021982416857545910432,271,62,750,0,5931,4.0000000000000017763,7.4192017128507252721,117.18408179913798505,0.022212571515169948765);
INSERT INTO iterations VALUES(1,'TKED',0,3,0.29999999999999998889,7767271716630632912,'IHHIHHIHHH',1,19.060418972305114948,0.04760625145329822061,0.12858507304418242966,370,245,819,0,7542,21.80000000000003979,19.559854740493964442,1.9571530386073996421,0.13906145031040292869);
INSERT INTO iterations VALUES(1,'TKED',0,4,0.29999999999999998889,6408042069654220439,'IHHHHHHIIH',0,0.0,1.650532004908878747,3.3016452162892053756,600,0,1122,0,6037,0.0,0.0,1.2880630250941371706,3.4401901476480665209);
INSERT INTO iterations VALUES(1,'TKED',0,5,0.29999999999999998889,5287416657376668327,'HHHHHHIHII',2,65416.832284471216553,0.049999999209277667944,0.0042322644501714516696,346,18,563,0,3994,14.599999999999964117,19.16239988137895267,1699.2625083832092513,0.0042352247290627998213);
INSERT INTO iterations VALUES(1,'TKED',1,0,0.9000000000000000222,7848113933412634423,'IIIIIIIIHI',0,0.0,25.654997968853372469,8.1568756257362675654,600,0,1197,0,9600,0.0,0.0,0.27966719645237242408,5.7204932762539542068);
INSERT INTO iterations VALUES(1,'TKED',1,1,0.9000000000000000222,5554987364492603078,'IIIIIIIIIH',0,0.0,27.990771608812668347,6.535482787913020175,600,0,599,0,4423,0.0,0.0,0.47525991706782155787,4.6580193931035447363);
INSERT INTO iterations VALUES(1,'TKED',1,2,0.9000000000000000222,3788527925172660362,'IIIIIIHIII',0,0.0,16.427856384714555559,6.1816942350323538235,600,0,1197,0,7824,0.0,0.0,0.44000689529191688853,4.5794163999166226375);
INSERT INTO iterations VALUES(1,'TKED',1,3,0.9000000000000000222,7767271716630632912,'IIIIIHIIII',0,0.0,3.5532667619723747876,8.6772882723758772982,600,0,1197,0,6241,0.0,0.0,0.23141698277240407843,4.485330923930706426);
INSERT INTO iterations VALUES(1,'TKED',1,4,0.9000000000000000222,6408042069654220439,'IIIIIHIIII',0,0.0,8.0503234549679341114,8.8985288800792528007,600,0,1197,0,6140,0.0,0.0,0.30777297341353498927,4.3035803116099931031);
INSERT INTO iterations VALUES(1,'TKED',1,5,0.9000000000000000222,5287416657376668327,'IIIIIHIIII',0,0.0,6.7701686617990342043,2.504043417418316153,589,0,1175,0,7046,0.99999999999999988897,0.28749100877412259169,1.6874374343736742165,2.1031902524184578062);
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
  struck_type       TEXT    NOT NULL, delta_v_front_mps REAL, delta_v_rear_mps REAL, injury_risk REAL,
  PRIMARY KEY (study_id, algorithm, mpr_index, iteration, car),
  FOREIGN KEY (study_id, algorithm, mpr_index, iteration)
    REFERENCES iterations(study_id, algorithm, mpr_index, iteration) ON DELETE CASCADE
) WITHOUT ROWID;
INSERT INTO crashes VALUES(1,'TKED',0,0,5,47.60000000000000142,0.02413889947277969572,0.28173000811426618383,'HV','ICV',0.012933412440407221141,0.011205487032372476313,2.7569936486971723828e-14);
INSERT INTO crashes VALUES(1,'TKED',0,1,2,7.3000000000000007105,4.8678535953022743498,11414.018872149776143,'HV','leader',2.2180743112551488671,2.6497792840471254827,4.8573675002999313603e-05);
INSERT INTO crashes VALUES(1,'TKED',0,1,7,46.0,0.021415717930557156417,0.15104301179353915585,'ICV','HV',0.0072664176424155416111,0.014149300288141616541,3.9493271535281373493e-14);
INSERT INTO crashes VALUES(1,'TKED',0,1,8,53.100000000000001421,0.15625921037792650514,8.4861665744326444382,'ICV','ICV',0.10895141919891125625,0.047307791179015248883,1.3884006985891608495e-10);
INSERT INTO crashes VALUES(1,'TKED',0,1,10,49.0,0.032606090362799489135,0.59937987547220927808,'HV','ICV',0.016769874756646093588,0.015836215606153392077,7.7929615466244602814e-14);
INSERT INTO crashes VALUES(1,'TKED',0,2,2,6.9000000000000003552,4.6713317743706239681,8812.1357575424281091,'HV','leader',3.1069346715673482606,1.5643971028032757075,9.1806170117503385153e-05);
INSERT INTO crashes VALUES(1,'TKED',0,3,9,23.200000000000002842,0.21619606845815209084,19.060418972305114948,'HV','ICV',0.10618890724038698714,0.11000716121776507594,1.4430025125009304803e-10);
INSERT INTO crashes VALUES(1,'TKED',0,5,2,5.0,13.908697867590300134,65372.593116907366491,'HV','leader',7.2284008863135014166,6.6802969812767978297,0.0026827826880665823182);
INSERT INTO crashes VALUES(1,'TKED',0,5,5,13.700000000000001065,0.27260536853425354486,44.239167563852404897,'HV','HV',0.13233489345263338421,0.14027047508162021616,3.8145940594590251704e-10);
CREATE TABLE chunks (
  study_id         INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  point_index      INTEGER NOT NULL,            -- algorithm_index * n_mprs + mpr_index
  first_iteration  INTEGER NOT NULL,
  count            INTEGER NOT NULL CHECK (count > 0),
  committed_at     TEXT    NOT NULL,            -- RFC 3339, UTC
  PRIMARY KEY (study_id, point_index, first_iteration)
) WITHOUT ROWID;
INSERT INTO chunks VALUES(1,0,0,6,'2026-12-17T12:37:09Z');
INSERT INTO chunks VALUES(1,1,0,6,'2026-12-17T12:37:14Z');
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
INSERT INTO idempotency_keys VALUES('local','tked-before-newton','9303d04060f6d31b735557a71b3c6aef9b1ab317586cfa7d2d321df2335aaebd',1,'2026-12-17T12:37:06Z');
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
INSERT INTO claims VALUES(1,'not_covered','2026-12-17T12:37:14Z');
CREATE TABLE server_identity (
  id  TEXT NOT NULL
);
INSERT INTO server_identity VALUES('e9cd61342130');
CREATE TABLE owner_quotas (
  owner               TEXT    PRIMARY KEY,
  max_stored_studies  INTEGER CHECK (max_stored_studies >= 0),
  max_stored_bytes    INTEGER CHECK (max_stored_bytes >= 0),
  updated_at          TEXT    NOT NULL            -- RFC 3339, UTC
) WITHOUT ROWID;
CREATE INDEX studies_by_status ON studies (status, id);
CREATE INDEX studies_by_owner ON studies (owner, id);
CREATE INDEX studies_stored_by_owner ON studies (owner, purged_at, stored_bytes);
PRAGMA user_version = 8;
COMMIT;
