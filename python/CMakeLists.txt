# python/: the Python module `overcast` (pybind11 and NumPy from Debian). The package is
# overcast/__init__.py (pure Python: the public names, re-exported) and the compiled
# overcast._overcast, which links the libraries the command line links (tools' library, baker,
# runtime), so the module and the CLI compute with the same code.
#
# Built into ${PROJECT_BINARY_DIR}/python/overcast (PYTHONPATH=build/python for the tests);
# installed (component python) into OVERCAST_PYTHON_INSTALL_DIR under the prefix, where the
# system Python finds it: lib/python3.X/dist-packages on Debian (on sys.path for /usr/local and /usr).
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(OVERCAST_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the overcast Python package, relative to the prefix")

set(package_dir ${PROJECT_BINARY_DIR}/python/overcast)
pybind11_add_module(overcast_python MODULE src/overcast_py.cpp)
set_target_properties(overcast_python PROPERTIES OUTPUT_NAME _overcast LIBRARY_OUTPUT_DIRECTORY ${package_dir})
# TinyGLTF first, as for the tool (baker/CMakeLists.txt: libdraco carries its own copy).
target_link_libraries(overcast_python PRIVATE TinyGLTF::TinyGLTF overcast_tools overcast::baker overcast::runtime
                      overcast::format overcast::codec overcast_version overcast_warnings)
# pybind11's own headers are third-party code: no warnings of ours on them.
target_include_directories(overcast_python SYSTEM PRIVATE ${pybind11_INCLUDE_DIRS} ${Python3_INCLUDE_DIRS})

set(python_sources overcast/__init__.py overcast/__init__.pyi overcast/py.typed)
foreach(f IN LISTS python_sources)
  configure_file(${f} ${PROJECT_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

install(TARGETS overcast_python LIBRARY DESTINATION ${OVERCAST_PYTHON_INSTALL_DIR}/overcast COMPONENT python)
install(FILES ${python_sources} DESTINATION ${OVERCAST_PYTHON_INSTALL_DIR}/overcast COMPONENT python)
