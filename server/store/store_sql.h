// store/'s own SQL spellings, shared by its .cc files (not a public header).
#ifndef PLATOONLAB_STORE_STORE_SQL_H_
#define PLATOONLAB_STORE_STORE_SQL_H_

// The active set (study::IsActive) as SQL: its one spelling in store/.
#define ACTIVE_STATUSES "('accepted', 'running')"

#endif  // PLATOONLAB_STORE_STORE_SQL_H_
