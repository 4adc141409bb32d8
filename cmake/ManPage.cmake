# Writes OUTPUT, the envmap(1) man page, from the tool's own help: `envmap --help` (commands
# and exit codes) and `envmap <command> --help` for every command it lists, so the page says
# what the installed tool does. Run at build time by cmake/Install.cmake:
#   cmake -DENVMAP=build/bin/envmap -DVERSION=0.1.0 -DOUTPUT=envmap.1 -P cmake/ManPage.cmake
foreach(v ENVMAP VERSION OUTPUT)
  if(NOT ${v})
    message(FATAL_ERROR "ManPage: pass -D${v}=...")
  endif()
endforeach()

function(envmap_help out)
  execute_process(COMMAND "${ENVMAP}" ${ARGN} --help OUTPUT_VARIABLE text RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR text STREQUAL "")
    message(FATAL_ERROR "ManPage: '${ENVMAP} ${ARGN} --help' failed (${rc})")
  endif()
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# Help text as roff: backslashes and hyphens escaped, no line read as a request, verbatim.
function(envmap_roff text out)
  string(REPLACE "\\" "\\e" text "${text}")
  string(REPLACE "-" "\\-" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  string(STRIP "${text}" text)
  set(${out} ".nf\n${text}\n.fi\n" PARENT_SCOPE)
endfunction()

envmap_help(top)
# The command list: the indented lines after "commands:" up to the first blank line.
string(REGEX MATCH "commands:\n([^\n]+\n)+" block "${top}")
string(REGEX MATCHALL "\n  [a-z][a-z-]*" names "${block}")
if(NOT names)
  message(FATAL_ERROR "ManPage: no commands in '${ENVMAP} --help'")
endif()

envmap_roff("${top}" top_roff)
set(page ".\\\" Generated from the help of envmap ${VERSION} by cmake/ManPage.cmake: do not edit.\n")
string(APPEND page ".TH ENVMAP 1 \"\" \"libenvmap ${VERSION}\" \"User Commands\"\n")
string(APPEND page ".SH NAME\nenvmap \\- convert, bake, analyze and preview environment maps\n")
string(APPEND page ".SH SYNOPSIS\n.B envmap\n.I command\n[\\fIoptions\\fR]\n.br\n.B envmap\n\\-\\-version | \\-\\-help\n")
string(APPEND page ".SH DESCRIPTION\n${top_roff}")
string(APPEND page ".SH COMMANDS\n")
foreach(n IN LISTS names)
  string(STRIP "${n}" n)
  envmap_help(help ${n})
  envmap_roff("${help}" roff)
  string(APPEND page ".SS ${n}\n${roff}")
endforeach()
string(APPEND page ".SH SEE ALSO\nThe libenvmap README (library, formats, layouts) and docs/ of its source tree.\n")

file(WRITE "${OUTPUT}.tmp" "${page}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
