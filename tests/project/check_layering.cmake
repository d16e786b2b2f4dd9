# Fails when a module's sources include headers of a module it may not depend on
# (codec <- format <- baker <- scenes, runtime <- render <- vulkan <- backends <- tools; runtime <- capi;
# render's folder nests its backends: render/vulkan, render/backends).
set(rules
  "codec:format,baker,scenes,runtime,render,vulkan,backends"
  "format:baker,scenes,runtime,render,vulkan,backends"
  "baker:scenes,runtime,render,vulkan,backends"
  "scenes:runtime,render,vulkan,backends"
  "runtime:baker,scenes,render,vulkan,backends"
  "render:baker,scenes,vulkan,backends"
  "vulkan:baker,scenes,backends"
  "backends:baker,scenes"
  "capi:baker,scenes,render,vulkan,backends")
set(dirs_codec codec)
set(dirs_format format)
set(dirs_baker baker)
set(dirs_scenes scenes)
set(dirs_runtime runtime)
set(dirs_render render/include render/src)
set(dirs_vulkan render/vulkan)
set(dirs_backends render/backends)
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
