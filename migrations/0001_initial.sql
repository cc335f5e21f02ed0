-- PlatoonLab schema, version 1: studies and their per-iteration and per-crash
-- records (docs/model.md section 7). Append-only: later changes go in 0002_*.sql.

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
);

-- One row per simulated iteration; the key makes a re-run of a chunk harmless.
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

-- One row per recorded crash (first contact of a pair, striking car not pushed).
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
