# Durable storage of a perceptual memory, its tokens, its audit trail, its
# review queue and the fleet's sightings, in SQLite (the
# embedded default) or PostgreSQL (shared by replicas), behind one
# interface. Depends on the memory's types only; sqlite3.h and libpq-fe.h
# stay in .cc files. Tokens are hashed with OpenSSL's SHA-256.
add_library(objmem_storage
  audit_trail.cc
  instance_codec.cc
  memory_store.cc
  migration.cc
  postgres_audit_trail.cc
  postgres_connection.cc
  postgres_memory_store.cc
  postgres_review_queue.cc
  postgres_sighting_store.cc
  postgres_token_store.cc
  review_queue.cc
  sqlite_audit_trail.cc
  sqlite_database.cc
  sqlite_memory_store.cc
  sqlite_review_queue.cc
  sqlite_sighting_store.cc
  sqlite_token_store.cc
  sighting_store.cc
  storage.cc
  token_store.cc
)
objmem_room(objmem_storage storage)
target_link_libraries(objmem_storage
  PUBLIC objmem_memory absl::status absl::statusor
  PRIVATE SQLite::SQLite3 PostgreSQL::PostgreSQL OpenSSL::Crypto
          absl::strings)
