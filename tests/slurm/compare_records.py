#!/usr/bin/env python3
"""Exit 0 when study A_ID of A.sqlite and study B_ID of B.sqlite hold the same
iteration and crash records, value for value (floats compared exactly)."""
import sqlite3
import sys

def rows(path, study, table, cols):
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    sql = f"SELECT {cols} FROM {table} WHERE study_id = ? ORDER BY algorithm, mpr_index, iteration"
    if table == "crashes":
        sql += ", car"
    out = db.execute(sql, (study,)).fetchall()
    db.close()
    return out

a, a_id, b, b_id = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
ok = True
for table in ("iterations", "crashes"):
    db = sqlite3.connect(f"file:{a}?mode=ro", uri=True)
    cols = [r[1] for r in db.execute(f"PRAGMA table_info({table})") if r[1] != "study_id"]
    db.close()
    ra = rows(a, a_id, table, ", ".join(cols))
    rb = rows(b, b_id, table, ", ".join(cols))
    if ra != rb:
        ok = False
        print(f"{table}: {len(ra)} rows vs {len(rb)} rows differ", file=sys.stderr)
    elif table == "iterations" and not ra:
        ok = False
        print("no iterations stored", file=sys.stderr)
sys.exit(0 if ok else 1)
