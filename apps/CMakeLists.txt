# One binary per app, all in build/bin/. Apps are thin: parse, load config, call the library.
add_compile_definitions(SMARTWAY_VERSION="${PROJECT_VERSION}")
smartway_app(smartway_info DEPS smartway_core)
