# Fails when a source of one of core/'s libraries includes a header it may not use:
# one of a core library that it does not link, or anything of proto/, server/,
# client/, gRPC or protobuf. Run by the build (core/CMakeLists.txt) before each
# library compiles, and by CTest on a fixture that breaks the rule.
#   cmake -DLIBRARY=tracking -DALLOWED="core/tracking;core/geometry" \
#         -DSOURCES="a.cc;a.h" [-DSTAMP=file] -P check_layering.cmake
cmake_minimum_required(VERSION 3.25)
if(NOT DEFINED LIBRARY OR NOT DEFINED SOURCES)
  message(FATAL_ERROR "check_layering: LIBRARY and SOURCES are required")
endif()
set(violations "")
foreach(source IN LISTS SOURCES)
  file(STRINGS "${source}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  foreach(line IN LISTS includes)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*)[>\"].*$" "\\1" header "${line}")
    if(header MATCHES "^(proto|server|client|tests)/" OR header MATCHES "^(grpc|grpcpp|google/protobuf)/"
       OR header MATCHES "\\.pb\\.h$")
      list(APPEND violations "${source}: ${header} (core knows nothing of the service)")
    elseif(header MATCHES "^core/([a-z_]+)/")
      set(used "core/${CMAKE_MATCH_1}")
      if(NOT used IN_LIST ALLOWED)
        list(APPEND violations "${source}: ${header} (${LIBRARY} does not link ${used})")
      endif()
    elseif(header MATCHES "^core/")
      list(APPEND violations "${source}: ${header} (core's headers live in a library's folder)")
    endif()
  endforeach()
endforeach()
if(violations)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "layering: core/${LIBRARY} includes what it may not:\n  ${text}")
endif()
if(DEFINED STAMP)
  file(TOUCH "${STAMP}")
endif()
