-- PlatoonLab schema, version 8: sweeps (docs/model.md, "Sweeps"). A study may
-- sweep one or two parameters besides the MPR; its sweep is kept as the JSON
-- text it was accepted with, [{"key": ..., "values": [...]}, ...], and '' for a
-- study without one (every study stored before this version). Records keep
-- their columns: a sweep study's mpr_index is its point index
-- (sweep_index * n_mprs + mpr_index), which is the MPR's index without a sweep.
ALTER TABLE studies ADD COLUMN sweep_json TEXT NOT NULL DEFAULT '';
