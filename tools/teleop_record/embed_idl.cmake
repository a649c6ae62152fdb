# cmake -DIDL=<teleop.idl> -DOUT=<header> -P embed_idl.cmake
# Writes the IDL source as a C++ string constant, so every recording carries the exact text
# its CDR bytes were produced from (MCAP schema encoding "omgidl").
file(READ ${IDL} _text)
string(FIND "${_text}" ")teleop_idl\"" _clash)
if(NOT _clash EQUAL -1)
  message(FATAL_ERROR "${IDL} contains the raw-string delimiter )teleop_idl\"")
endif()
file(WRITE ${OUT}.tmp
  "// Generated from ${IDL} by embed_idl.cmake: do not edit.\n#pragma once\n\n"
  "namespace teleop::record_tool {\ninline constexpr const char* kTeleopIdl = R\"teleop_idl(${_text})teleop_idl\";\n}\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUT}.tmp)
