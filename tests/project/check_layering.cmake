# Fails when a module's sources include headers of a module it may not depend on
# (codec <- format <- baker <- scenes, runtime <- render <- vulkan <- tools; runtime <- capi).
set(rules
  "codec:format,baker,scenes,runtime,vulkan"
  "format:baker,scenes,runtime,vulkan"
  "baker:scenes,runtime,vulkan"
  "scenes:runtime,render,vulkan"
  "runtime:baker,scenes,render,vulkan"
  "render:baker,scenes,vulkan"
  "capi:baker,scenes,render,vulkan")
set(dirs_codec codec)
set(dirs_format format)
set(dirs_baker baker)
set(dirs_scenes scenes)
set(dirs_runtime runtime/include runtime/src)
set(dirs_render render)
set(dirs_capi capi)
set(failures "")
foreach(rule IN LISTS rules)
  string(REPLACE ":" ";" parts "${rule}")
  string(REPLACE "," ";" parts "${parts}")
  list(GET parts 0 module)
  list(SUBLIST parts 1 -1 forbidden)
  set(files "")
  foreach(d IN LISTS dirs_${module})
    file(GLOB_RECURSE f ${SOURCE_DIR}/${d}/*.hpp ${SOURCE_DIR}/${d}/*.cpp ${SOURCE_DIR}/${d}/*.h)
    list(APPEND files ${f})
  endforeach()
  foreach(file IN LISTS files)
    file(STRINGS ${file} includes REGEX "^[ \t]*#[ \t]*include")
    foreach(line IN LISTS includes)
      foreach(bad IN LISTS forbidden)
        if(line MATCHES "overcast/${bad}/")
          list(APPEND failures "${file}: ${module} may not include ${line}")
        endif()
      endforeach()
    endforeach()
  endforeach()
endforeach()
if(failures)
  string(REPLACE ";" "\n" msg "${failures}")
  message(FATAL_ERROR "layering violations:\n${msg}")
endif()
message(STATUS "layering: ok")
