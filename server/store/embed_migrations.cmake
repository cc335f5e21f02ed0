# Writes OUT: a C++ table of every migrations/NNNN_*.sql, in order, so that the
# binary carries the schema it was built with.
file(GLOB files ${MIGRATIONS_DIR}/[0-9][0-9][0-9][0-9]_*.sql)
list(SORT files)
set(body "")
foreach(f ${files})
  get_filename_component(name ${f} NAME)
  file(READ ${f} sql)
  string(APPEND body "    {\"${name}\", R\"platoonlab_sql(${sql})platoonlab_sql\"},\n")
endforeach()
file(WRITE ${OUT}.tmp "// Generated from migrations/ by embed_migrations.cmake.\n#include \"store/migrations.h\"\n\nnamespace platoonlab::store {\n\nconst std::vector<Migration>& EmbeddedMigrations() {\n  static const std::vector<Migration> m = {\n${body}  };\n  return m;\n}\n\n}  // namespace platoonlab::store\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
