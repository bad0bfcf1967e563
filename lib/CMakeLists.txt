# One static library per subsystem. Who may use whom is lib/layers.md, the one layer table:
# it is read here into SMARTWAY_LAYER_USES_<layer>, and smartway_library refuses a DEPS entry
# smartway_<other> that the table does not allow.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/layers.md)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/layers.md layer_rows REGEX "^\\| `[a-z]+` \\|")
foreach(row ${layer_rows})
  string(REGEX MATCH "^\\| `([a-z]+)` \\| ([^|]*)\\|" _ "${row}")
  set(layer ${CMAKE_MATCH_1})
  string(REGEX MATCHALL "`[a-z]+`" uses "${CMAKE_MATCH_2}")
  string(REPLACE "`" "" uses "${uses}")
  set(SMARTWAY_LAYER_USES_${layer} ${uses} CACHE INTERNAL "layers ${layer} may use (lib/layers.md)")
  list(APPEND SMARTWAY_LAYERS ${layer})
endforeach()
set(SMARTWAY_LAYERS ${SMARTWAY_LAYERS} CACHE INTERNAL "layers of lib/layers.md")

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(data)
add_subdirectory(model)
add_subdirectory(eval)
add_subdirectory(train)
add_subdirectory(llm)
add_subdirectory(nav)
add_subdirectory(report)
