-- The paper's claims checked on a finished study's records (docs/api.md, "Claims"):
-- one platoonlab.claims/1 document per successful study, computed once from its
-- iterations and crashes when the study finishes, so that no request scans records.
CREATE TABLE claims (
  study_id     INTEGER PRIMARY KEY REFERENCES studies(id) ON DELETE CASCADE,
  document     TEXT    NOT NULL,            -- the platoonlab.claims/1 JSON
  computed_at  TEXT    NOT NULL             -- RFC 3339, UTC
);
