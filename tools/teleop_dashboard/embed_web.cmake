# cmake -DHTML=<index.html> -DJS=<dashboard.js> -DINPUT_JS=<input.js> -DOUT=<header> -P embed_web.cmake
# Writes the page and its script as C++ string constants, so the installed program serves them
# without a data directory (only Chart.js comes from the system path, Debian's package).
file(READ ${HTML} _html)
file(READ ${JS} _js)
file(READ ${INPUT_JS} _input_js)
foreach(_text IN ITEMS "${_html}" "${_js}" "${_input_js}")
  string(FIND "${_text}" ")teleop_web\"" _clash)
  if(NOT _clash EQUAL -1)
    message(FATAL_ERROR "a web file contains the raw-string delimiter )teleop_web\"")
  endif()
endforeach()
file(WRITE ${OUT}.tmp
  "// Generated from ${HTML}, ${JS} and ${INPUT_JS} by embed_web.cmake: do not edit.\n#pragma once\n\n"
  "namespace teleop::dashboard::web {\n"
  "inline constexpr const char* kIndexHtml = R\"teleop_web(${_html})teleop_web\";\n"
  "inline constexpr const char* kDashboardJs = R\"teleop_web(${_js})teleop_web\";\n"
  "inline constexpr const char* kInputJs = R\"teleop_web(${_input_js})teleop_web\";\n}\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUT}.tmp)
