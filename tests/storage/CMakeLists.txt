objmem_test(sqlite_database_test sqlite_database_test.cc objmem_storage
  SQLite::SQLite3)
objmem_test(memory_store_test memory_store_test.cc objmem_storage
  absl::strings)
# The stores beside the memory's: tokens, sightings, the audit trail and
# the review queue, in one binary.
objmem_test(token_store_test token_store_test.cc objmem_storage)
target_sources(token_store_test PRIVATE sighting_store_test.cc
  audit_trail_test.cc review_queue_test.cc)
objmem_test(migration_test migration_test.cc objmem_storage)
objmem_test(postgres_connection_test postgres_connection_test.cc objmem_storage
  PostgreSQL::PostgreSQL)
objmem_test(instance_codec_test instance_codec_test.cc objmem_storage)
