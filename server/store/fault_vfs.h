// A test hook: a SQLite VFS over the default one that fails chosen calls while
// a control file exists. Inert unless the environment variable
// PLATOONLAB_FAULT_FILE names that file when the first connection opens:
//   echo "xWrite IOERR" > "$PLATOONLAB_FAULT_FILE"   # every xWrite fails
//   rm "$PLATOONLAB_FAULT_FILE"                      # the fault passes
// The file holds "<method> <code>": method xWrite, xSync or xLock; code BUSY,
// FULL or IOERR (docs/api.md, "Testing storage faults").
#ifndef PLATOONLAB_STORE_FAULT_VFS_H_
#define PLATOONLAB_STORE_FAULT_VFS_H_

namespace platoonlab::store {

// Registers the VFS as the default once, if PLATOONLAB_FAULT_FILE is set.
void InstallFaultVfsIfAsked();

}  // namespace platoonlab::store

#endif  // PLATOONLAB_STORE_FAULT_VFS_H_
