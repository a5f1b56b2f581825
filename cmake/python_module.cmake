# The Python package `smg`: python/smg/*.py plus the compiled module smg._smg (python/src/),
# assembled in BUILD/python/smg so that `PYTHONPATH=BUILD/python /usr/bin/python3 -c 'import smg'`
# works right after the build, and installed into the platform's site/dist-packages directory
# under the install prefix (SMG_PYTHON_INSTALL_DIR, relative to it).
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(SMG_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python/smg")

file(GLOB SMG_PYTHON_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/python/src/*.cpp)
pybind11_add_module(smg_python MODULE NO_EXTRAS ${SMG_PYTHON_BINDING_SOURCES})  # no LTO: the library is not LTO-built
set_target_properties(smg_python PROPERTIES OUTPUT_NAME _smg LIBRARY_OUTPUT_DIRECTORY ${SMG_PYTHON_PACKAGE_DIR})
target_compile_options(smg_python PRIVATE ${SMG_WARNINGS})
target_link_libraries(smg_python PRIVATE smg_core)
# The library is linked in statically; export only the module's init function.
target_link_options(smg_python PRIVATE -Wl,--exclude-libs,ALL)

# The package's Python files, its type stubs and py.typed, copied beside the module at every build that changed them.
file(GLOB SMG_PYTHON_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR}/python/smg ${CMAKE_SOURCE_DIR}/python/smg/*.py
     ${CMAKE_SOURCE_DIR}/python/smg/*.pyi ${CMAKE_SOURCE_DIR}/python/smg/py.typed)
set(SMG_PYTHON_COPIES)
foreach(f IN LISTS SMG_PYTHON_FILES)
  add_custom_command(OUTPUT ${SMG_PYTHON_PACKAGE_DIR}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/python/smg/${f} ${SMG_PYTHON_PACKAGE_DIR}/${f}
                     DEPENDS ${CMAKE_SOURCE_DIR}/python/smg/${f})
  list(APPEND SMG_PYTHON_COPIES ${SMG_PYTHON_PACKAGE_DIR}/${f})
endforeach()
add_custom_target(smg_python_files ALL DEPENDS ${SMG_PYTHON_COPIES})
add_dependencies(smg_python smg_python_files)

# Where pip would put a package for this Python, relative to the prefix: e.g. Debian's
# lib/python3.11/dist-packages (its scheme puts /usr/local's there), else lib/python3.X/site-packages.
if(NOT DEFINED SMG_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c [=[
import sysconfig
scheme = sysconfig.get_default_scheme() if hasattr(sysconfig, "get_default_scheme") else sysconfig._get_default_scheme()
path = sysconfig.get_path("platlib", scheme, {"base": "/PREFIX", "platbase": "/PREFIX"})[len("/PREFIX/"):]
if scheme == "posix_local" and path.startswith("local/"):
    path = path[len("local/"):]  # Debian's default scheme adds /local to /usr; CMake's prefix is /usr/local already
print(path)
]=]
    OUTPUT_VARIABLE SMG_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  set(SMG_PYTHON_INSTALL_DIR "${SMG_PYTHON_INSTALL_DIR}" CACHE STRING
      "Directory under the install prefix for the Python package smg")
endif()
install(TARGETS smg_python LIBRARY DESTINATION ${SMG_PYTHON_INSTALL_DIR}/smg)
install(DIRECTORY python/smg/ DESTINATION ${SMG_PYTHON_INSTALL_DIR}/smg FILES_MATCHING PATTERN "*.py" PATTERN "*.pyi" PATTERN "py.typed"
        PATTERN "__pycache__" EXCLUDE)
