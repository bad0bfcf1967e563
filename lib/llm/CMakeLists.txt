find_package(CURL REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
smartway_library(llm
  SOURCES chat.cpp client.cpp response_cache.cpp
  DEPS smartway_core CURL::libcurl SQLite::SQLite3 OpenSSL::Crypto)
