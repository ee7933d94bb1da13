# Fetches three and esbuild (package.json's exact versions) and bundles src/replay.js into
# OUT/replay.js. Never fails the build: on any error it removes OUT/replay.js, writes the reason to
# OUT/unavailable.txt (which `counterpoise view` prints) and warns.
file(MAKE_DIRECTORY ${WORK})
file(COPY ${SOURCE}/package.json DESTINATION ${WORK})
file(REMOVE ${OUT}/unavailable.txt)

function(give_up reason)
  file(REMOVE ${OUT}/replay.js)
  file(WRITE ${OUT}/unavailable.txt "${reason}")
  message(WARNING "counterpoise view is disabled: ${reason}")
endfunction()

# A registry out of reach fails within minutes, not npm's default quarter of an hour (the
# environment's own npm_config_* settings win).
foreach(setting fetch_retries=1 fetch_timeout=60000)
  string(REPLACE "=" ";" setting ${setting})
  list(GET setting 0 key)
  list(GET setting 1 value)
  if(NOT DEFINED ENV{npm_config_${key}})
    set(ENV{npm_config_${key}} ${value})
  endif()
endforeach()
execute_process(COMMAND ${NPM} install --no-audit --no-fund --no-save --loglevel=error
  WORKING_DIRECTORY ${WORK} RESULT_VARIABLE failed OUTPUT_VARIABLE output ERROR_VARIABLE output TIMEOUT 600)
if(failed)
  # npm's first lines say what failed (the code and the request); the rest is its stack.
  string(REPLACE "\n" ";" lines "${output}")
  list(SUBLIST lines 0 4 lines)
  list(JOIN lines "; " output)
  give_up("npm could not fetch three and esbuild from the npm registry at build time (${failed}): ${output}")
  return()
endif()
# The sources are not under WORK: esbuild finds the packages through NODE_PATH.
set(ENV{NODE_PATH} ${WORK}/node_modules)
execute_process(COMMAND ${WORK}/node_modules/.bin/esbuild ${SOURCE}/src/replay.js --bundle --format=iife --minify
  --legal-comments=none --target=es2020 --log-level=error --outfile=${OUT}/replay.js
  WORKING_DIRECTORY ${WORK} RESULT_VARIABLE failed OUTPUT_VARIABLE output ERROR_VARIABLE output)
if(failed)
  give_up("esbuild could not bundle the replay page: ${output}")
endif()
