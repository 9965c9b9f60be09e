# Durable storage of a perceptual memory and its tokens in SQLite. Depends on
# the memory's types only; sqlite3.h stays in .cc files. Tokens are hashed
# with OpenSSL's SHA-256.
add_library(objmem_storage
  memory_store.cc
  sqlite_database.cc
  token_store.cc
)
objmem_room(objmem_storage storage)
target_link_libraries(objmem_storage
  PUBLIC objmem_memory absl::status absl::statusor
  PRIVATE SQLite::SQLite3 OpenSSL::Crypto absl::strings)
