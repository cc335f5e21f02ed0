-- PlatoonLab schema, version 6: what an owner keeps, bounded (docs/api.md,
-- "Quotas"). Each study counts the bytes of what was written for it (its row,
-- its records and ledger rows at each chunk commit, its claims row), and a purge
-- marks it purged: a purged study counts neither as a stored study nor in bytes.
ALTER TABLE studies ADD COLUMN stored_bytes INTEGER NOT NULL DEFAULT 0;
ALTER TABLE studies ADD COLUMN purged_at TEXT;  -- RFC 3339, UTC; NULL: not purged

-- Studies written before this version: the same count, from their rows (8 bytes
-- a number, a text's length, one byte a column; store/records.cc).
UPDATE studies SET stored_bytes =
    15 + 8 * 7 + length(name) + length(owner) + length(status)
    + length(algorithms_json) + length(mprs_json) + length(config_json)
    + length(created_at)
  + COALESCE((SELECT SUM(16 + 8 * 14 + length(algorithm) + length(layout))
              FROM iterations WHERE study_id = studies.id), 0)
  + COALESCE((SELECT SUM(10 + 8 * 7 + length(algorithm) + length(striker_type)
                         + length(struck_type))
              FROM crashes WHERE study_id = studies.id), 0)
  + COALESCE((SELECT SUM(5 + 8 * 4 + length(committed_at))
              FROM chunks WHERE study_id = studies.id), 0)
  + COALESCE((SELECT 3 + 8 + length(document) + length(computed_at)
              FROM claims WHERE study_id = studies.id), 0);

-- A study dismissed with ?purge=true before this version has no records left.
UPDATE studies SET purged_at = finished_at
  WHERE status = 'dismissed'
    AND NOT EXISTS (SELECT 1 FROM chunks WHERE study_id = studies.id);

-- Per-owner overrides of serve's --max-stored-studies-per-owner and
-- --max-stored-mib-per-owner (platoonlab quota set); NULL: the server's own.
CREATE TABLE owner_quotas (
  owner               TEXT    PRIMARY KEY,
  max_stored_studies  INTEGER CHECK (max_stored_studies >= 0),
  max_stored_bytes    INTEGER CHECK (max_stored_bytes >= 0),
  updated_at          TEXT    NOT NULL            -- RFC 3339, UTC
) WITHOUT ROWID;

-- What the quota check sums, per owner, without reading the study rows.
CREATE INDEX studies_stored_by_owner ON studies (owner, purged_at, stored_bytes);
