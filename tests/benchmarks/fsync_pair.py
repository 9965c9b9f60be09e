"""Whether two SQLite files' commits are cheaper at once than one after the
other on this disk: the question behind a Teach's second fsync (objmem.db
and clouds.db, BENCHMARKS.md, "What it costs a Teach").

Each commit writes a group of 8 rows of 24 KB (a view's cloud) into one
file and 8 rows of 2.7 KB (its descriptors) into the other, both in WAL
mode with synchronous=FULL, as the server's store does.

Usage: python3 tests/benchmarks/fsync_pair.py serial|parallel COMMITS DIR
(DIR must be new; it is left for the caller to remove)
"""
import os
import sqlite3
import sys
import threading
import time


def connect(path):
    db = sqlite3.connect(path, isolation_level=None, check_same_thread=False)
    db.execute("PRAGMA journal_mode=WAL")
    db.execute("PRAGMA synchronous=FULL")
    db.execute("CREATE TABLE t(id INTEGER PRIMARY KEY, b BLOB)")
    return db


def commit(db, blob, first):
    db.execute("BEGIN")
    for i in range(8):
        db.execute("INSERT INTO t VALUES(?, ?)", (first + i, blob))
    db.execute("COMMIT")


def main():
    mode, commits, folder = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    os.makedirs(folder)
    clouds = connect(os.path.join(folder, "clouds.db"))
    main_db = connect(os.path.join(folder, "objmem.db"))
    cloud, descriptors = os.urandom(24000), os.urandom(2700)
    began = time.monotonic()
    for k in range(commits):
        if mode == "serial":
            commit(clouds, cloud, 8 * k)
            commit(main_db, descriptors, 8 * k)
        else:
            other = threading.Thread(target=commit, args=(clouds, cloud, 8 * k))
            other.start()
            commit(main_db, descriptors, 8 * k)
            other.join()
    elapsed = time.monotonic() - began
    print(f"{mode}: {commits} pairs, {elapsed / commits * 1000:.3f} ms a pair")


if __name__ == "__main__":
    main()
