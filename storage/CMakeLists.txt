# conelab::storage — SQLite: RAII wrapper, schema + migrations, the campaign store (one writer
# thread, batched transactions), compressed columnar trace chunks, the public SQL views.
find_package(ZLIB REQUIRED)
add_library(conelab_storage STATIC sqlite.cc trace_codec.cc campaign_store.cc campaign_queries.cc
  campaign_rows.cc schema.cc fault_vfs.cc)
add_library(conelab::storage ALIAS conelab_storage)
target_link_libraries(conelab_storage PUBLIC conelab::core conelab::proto SQLite::SQLite3
  PRIVATE ZLIB::ZLIB Threads::Threads conelab::warnings)
