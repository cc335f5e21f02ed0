#!/usr/bin/env python3
"""Mounts a FUSE file system that never answers at DIR, for the Slurm test's
stalled spool: every lookup under DIR blocks in the kernel, as on an NFS
server that stopped answering, until this process ends (then the kernel
aborts the connection and the calls fail with ENOTCONN).
   stall_fs.py DIR       prints "mounted" and waits; exits 77 without FUSE
The caller unmounts DIR (umount -l) after ending it."""
import ctypes
import os
import signal
import sys

target = sys.argv[1]
try:
    fd = os.open("/dev/fuse", os.O_RDWR)
except OSError as e:
    print("no FUSE: %s" % e, flush=True)
    sys.exit(77)
libc = ctypes.CDLL(None, use_errno=True)
opts = ("fd=%d,rootmode=40000,user_id=0,group_id=0" % fd).encode()
if libc.mount(b"platoonlab-stall", target.encode(), b"fuse", 0, opts) != 0:
    print("mount failed: %s" % os.strerror(ctypes.get_errno()), flush=True)
    sys.exit(77)
print("mounted", flush=True)
signal.pause()  # the INIT request is never read: every call waits
