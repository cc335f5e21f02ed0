-- The server's own identity: a random id made once per database. Cluster
-- executors put it in the names of the jobs they submit, so that a restarted
-- server re-adopts its own jobs and no other server's.
CREATE TABLE server_identity (
  id  TEXT NOT NULL
);
INSERT INTO server_identity (id) VALUES (lower(hex(randomblob(6))));
