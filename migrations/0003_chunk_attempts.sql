-- PlatoonLab schema, version 3: attempts of chunks that were started and have not
-- ended yet. A row is written (committed) before a chunk runs, removed with the
-- chunk's commit and given back when the chunk is abandoned on purpose (cancel, a
-- clean shutdown). What is left after a restart counts the times the process
-- died while running that chunk; at the limit the study fails instead of taking
-- the server down again (store/attempts.cc).
CREATE TABLE chunk_attempts (
  study_id         INTEGER NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  point_index      INTEGER NOT NULL,            -- algorithm_index * n_mprs + mpr_index
  first_iteration  INTEGER NOT NULL,
  attempts         INTEGER NOT NULL CHECK (attempts > 0),
  started_at       TEXT    NOT NULL,            -- RFC 3339, UTC: the latest attempt
  PRIMARY KEY (study_id, point_index, first_iteration)
) WITHOUT ROWID;
