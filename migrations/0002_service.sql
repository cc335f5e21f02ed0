-- PlatoonLab schema, version 2: what `platoonlab serve` needs on top of version 1 -
-- the durable work ledger, API tokens and idempotency keys.

-- Iterations over all (algorithm, MPR) points; 0 for studies written by the CLI.
ALTER TABLE studies ADD COLUMN iterations_total INTEGER NOT NULL DEFAULT 0;

CREATE INDEX studies_by_status ON studies (status, id);
CREATE INDEX studies_by_owner ON studies (owner, id);

-- The work ledger: one row per committed chunk, written in the same transaction
-- as the chunk's records. What is not covered here is still to do, so a restarted
-- server resumes every unfinished study from this table.
CREATE TABLE chunks (
  study_id         INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  point_index      INTEGER NOT NULL,            -- algorithm_index * n_mprs + mpr_index
  first_iteration  INTEGER NOT NULL,
  count            INTEGER NOT NULL CHECK (count > 0),
  committed_at     TEXT    NOT NULL,            -- RFC 3339, UTC
  PRIMARY KEY (study_id, point_index, first_iteration)
) WITHOUT ROWID;

-- API tokens: only the SHA-256 of a token is stored.
CREATE TABLE tokens (
  id          INTEGER PRIMARY KEY,
  user        TEXT    NOT NULL,
  sha256_hex  TEXT    NOT NULL UNIQUE,
  admin       INTEGER NOT NULL DEFAULT 0 CHECK (admin IN (0, 1)),
  created_at  TEXT    NOT NULL,
  revoked_at  TEXT
);

-- Idempotency-Key of POST /api/v1/studies, per owner: a repeated request with the
-- same key and body returns the same study.
CREATE TABLE idempotency_keys (
  owner         TEXT    NOT NULL,
  key           TEXT    NOT NULL,
  request_hash  TEXT    NOT NULL,
  study_id      INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  created_at    TEXT    NOT NULL,
  PRIMARY KEY (owner, key)
) WITHOUT ROWID;
