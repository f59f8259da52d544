# Builds binaries/linux64/Drillstring.so.  Configure with
#   cmake -S build -B _build/cmake -DFMI_HEADERS=<fmpy>/c-code -DPython3_EXECUTABLE=...
cmake_minimum_required(VERSION 3.16)
project(Drillstring C)

set(FMI_HEADERS "" CACHE PATH "directory with fmi2Functions.h (the installed fmpy's c-code/)")
set(FMU_DIR "${CMAKE_BINARY_DIR}/fmu" CACHE PATH "where the unzipped FMU tree is assembled")
option(MEMCHECK "also build the memory-check drivers of `make check-memory` (tests/memcheck)" OFF)
if(NOT EXISTS "${FMI_HEADERS}/fmi2Functions.h")
  message(FATAL_ERROR "FMI_HEADERS=${FMI_HEADERS} holds no fmi2Functions.h")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(ROOT "${CMAKE_CURRENT_SOURCE_DIR}/..")
# link-time optimisation of the FMUs where the toolchain has it (GCC and mingw-w64's do)
include(CheckIPOSupported)
check_ipo_supported(RESULT FMU_IPO OUTPUT FMU_IPO_WHY LANGUAGES C)
if(NOT FMU_IPO)
  message(STATUS "FMUs built without link-time optimisation: ${FMU_IPO_WHY}")
endif()

# SUNDIALS, static (PIC on Linux), so the FMU carries its solver and needs nothing
# beyond the C runtime: the version of Debian's libsundials-dev, built from Debian's
# source package by build/win64/sundials.py into SUNDIALS_ROOT (for Linux optimised,
# for Windows with -DCMAKE_TOOLCHAIN_FILE=build/win64/mingw-w64.cmake); on Linux
# without SUNDIALS_ROOT, libsundials-dev's own static archives.
set(SUNDIALS_COMPONENTS cvode nvecserial sunlinsoldense sunlinsolband sunmatrixdense sunmatrixband
                        sunnonlinsolnewton sunnonlinsolfixedpoint)
set(SUNDIALS_ROOT "" CACHE PATH "SUNDIALS built by build/win64/sundials.py (linux64 or win64 CACHE)")
if(WIN32 AND SUNDIALS_ROOT STREQUAL "")
  message(FATAL_ERROR "the win64 build needs SUNDIALS_ROOT (build/win64/sundials.py win64 CACHE)")
endif()
if(NOT SUNDIALS_ROOT STREQUAL "")
  foreach(lib ${SUNDIALS_COMPONENTS})
    set(SUNDIALS_${lib} "${SUNDIALS_ROOT}/lib/libsundials_${lib}.a")
    if(NOT EXISTS "${SUNDIALS_${lib}}")
      message(FATAL_ERROR "SUNDIALS_ROOT=${SUNDIALS_ROOT} holds no lib/libsundials_${lib}.a")
    endif()
    list(APPEND SUNDIALS_STATIC "${SUNDIALS_${lib}}")
  endforeach()
  set(SUNDIALS_INCLUDE "${SUNDIALS_ROOT}/include")
else()
  foreach(lib ${SUNDIALS_COMPONENTS})
    find_library(SUNDIALS_${lib} NAMES libsundials_${lib}.a REQUIRED)
    list(APPEND SUNDIALS_STATIC "${SUNDIALS_${lib}}")
  endforeach()
  find_path(SUNDIALS_INCLUDE cvode/cvode.h REQUIRED)
endif()
if(WIN32)
  set(PLATFORM win64)
  # the C runtime and libgcc linked in (the DLL needs only Windows' own DLLs), stripped
  set(PLATFORM_LINK_OPTIONS -static -static-libgcc -s)
  # mingw-w64's C99 printf family (%zu, %g as on Linux) instead of msvcrt's
  set(PLATFORM_DEFINITIONS __USE_MINGW_ANSI_STDIO=1)
else()
  set(PLATFORM linux64)
  set(PLATFORM_LINK_OPTIONS -static-libgcc)
  set(PLATFORM_DEFINITIONS "")
endif()
set(FMUS_DIR "${CMAKE_BINARY_DIR}/fmus" CACHE PATH "where the trees of the FMUs other than Drillstring are assembled")
option(SOURCE_FMU "write each FMU's sources/ and modelDescription.xml (the native build does)" ON)
# the source FMU's CVODE: the unpacked source package and a configured SUNDIALS
# (its include/ and lib/) of the same version (build/win64/sundials.py source / win64)
set(SUNDIALS_SOURCE_TREE "" CACHE PATH "Debian's SUNDIALS source package, unpacked")
set(SUNDIALS_SOURCE_PREFIX "" CACHE PATH "SUNDIALS configured and built from it (build/win64/sundials.py win64)")

# The generic FMI 2.0 layer: every FMU of the project links it.  The solver layer
# (CVODE) only the FMUs whose models integrate ODEs.
file(GLOB FMI_LAYER_SOURCES "${ROOT}/fmu-src/fmi2/*.c")
file(GLOB SOLVER_SOURCES "${ROOT}/fmu-src/solver/*.c")

# add_fmu(NAME TABLE_DIR SOURCES...): one FMU binary from the generic layer, the
# tables in TABLE_DIR (variables/*.csv, types.csv) and the model sources; SUNDIALS
# is linked when the sources include the solver layer.
function(add_fmu NAME TABLE_DIR)
  set(GEN "${CMAKE_BINARY_DIR}/generated/${NAME}")
  set(TREE "${FMUS_DIR}/${NAME}")
  if(NAME STREQUAL "Drillstring")
    set(TREE "${FMU_DIR}")
  endif()
  file(GLOB TABLES "${TABLE_DIR}/variables/*.csv" "${TABLE_DIR}/types.csv")
  add_custom_command(
    OUTPUT "${GEN}/modelDescription.xml" "${GEN}/variables.h" "${GEN}/variables.c"
    COMMAND Python3::Interpreter "${ROOT}/modelDescription/generate.py" --fmu ${NAME} "${GEN}"
    DEPENDS "${ROOT}/modelDescription/generate.py" ${TABLES}
    COMMENT "Generating modelDescription.xml and variables.[ch] of ${NAME} from its variable table")
  set_property(GLOBAL PROPERTY FMU_MODEL_SOURCES_${NAME} ${ARGN})
  add_library(${NAME} SHARED ${FMI_LAYER_SOURCES} ${ARGN} "${GEN}/variables.c")
  target_include_directories(${NAME} PRIVATE "${ROOT}/fmu-src" "${GEN}" "${FMI_HEADERS}" "${SUNDIALS_INCLUDE}")
  # -O3: its vectorised loops take a fifth off the FE model's instructions, 3-4 % off the
  # others'; link-time optimisation inlines the small functions of one file that another's
  # hot loop calls (the clocks of the wave and depth records, the solver's time): 2-7 %.
  # Without -ffast-math or -march (no FMA) the results are -O2's, bit for bit.
  target_compile_options(${NAME} PRIVATE -std=c99 -Wall -Wextra -Werror -Wno-unused-parameter
                         -fvisibility=hidden -O3)
  if(FMU_IPO)
    set_target_properties(${NAME} PROPERTIES INTERPROCEDURAL_OPTIMIZATION ON)
  endif()
  target_compile_definitions(${NAME} PRIVATE _POSIX_C_SOURCE=200809L ${PLATFORM_DEFINITIONS})
  set(LIBRARIES "")
  set(LIBRARY_WORDS "")
  if(ARGN MATCHES "fmu-src/solver/")
    set(LIBRARIES -Wl,--start-group ${SUNDIALS_STATIC} -Wl,--end-group)
    string(REPLACE ";" " " LIBRARY_WORDS "${SUNDIALS_COMPONENTS}")
  endif()
  target_link_libraries(${NAME} PRIVATE ${LIBRARIES} m ${PLATFORM_LINK_OPTIONS} -Wl,--exclude-libs,ALL
                        -Wl,--no-undefined)
  # a DLL is a RUNTIME output on Windows, a shared object a LIBRARY one
  set_target_properties(${NAME} PROPERTIES PREFIX "" OUTPUT_NAME "${NAME}"
                        LIBRARY_OUTPUT_DIRECTORY "${TREE}/binaries/${PLATFORM}"
                        RUNTIME_OUTPUT_DIRECTORY "${TREE}/binaries/${PLATFORM}")
  if(NOT SOURCE_FMU)
    return()
  endif()
  # the source FMU: sources/ with the C files, the project headers they include,
  # CVODE's sources (Debian's source package, see SUNDIALS_SOURCE_TREE),
  # buildDescription.xml and a CMakeLists.txt for users (build/source_fmu.py), and
  # <SourceFiles> in modelDescription.xml
  set(SOURCE_STEP "")
  set(SUNDIALS_ARGS "")
  if(NOT LIBRARY_WORDS STREQUAL "")
    set(SUNDIALS_ARGS "--sundials-tree=${SUNDIALS_SOURCE_TREE}" "--sundials-prefix=${SUNDIALS_SOURCE_PREFIX}"
                      "--libraries=${LIBRARY_WORDS}")
  endif()
  if(LIBRARY_WORDS STREQUAL "" OR EXISTS "${SUNDIALS_SOURCE_TREE}/include/cvode/cvode.h")
    set(SOURCE_STEP
      COMMAND Python3::Interpreter "${ROOT}/build/source_fmu.py" --name ${NAME} --root "${ROOT}" --generated "${GEN}"
              --out "${TREE}/sources" --model-description "${TREE}/modelDescription.xml" ${SUNDIALS_ARGS}
              ${FMI_LAYER_SOURCES} ${ARGN} "${GEN}/variables.c")
  endif()
  add_custom_command(TARGET ${NAME} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy "${GEN}/modelDescription.xml" "${TREE}/modelDescription.xml"
    ${SOURCE_STEP}
    VERBATIM)
  set_target_properties(${NAME} PROPERTIES LINK_DEPENDS
                        "${ROOT}/build/source_fmu.py;${ROOT}/build/source-fmu/CMakeLists.txt")
endfunction()

file(GLOB_RECURSE DRILLSTRING_SOURCES "${ROOT}/fmu-src/drillstring/*.c")
add_fmu(Drillstring "${ROOT}/modelDescription/drillstring" ${SOLVER_SOURCES} ${DRILLSTRING_SOURCES})

# The top drive (controller + motor) for the Drillstring's torque mode: the same FMI
# layer, its own model and registry (not fmu-src/drillstring/registry.c), no solver.
file(GLOB TOPDRIVE_SOURCES "${ROOT}/fmu-src/topdrive/*.c")
add_fmu(TopDrive "${ROOT}/modelDescription/topdrive" ${TOPDRIVE_SOURCES})

# The harness's stepping loop in C (fmu-src/runner/runner.c): not part of an FMU, no
# FMI headers, no solver; `make fmu` copies it next to dist/Drillstring.fmu, where
# python-harness/drillsim/runner.py finds it.
add_library(drillsim_runner SHARED "${ROOT}/fmu-src/runner/runner.c")
target_compile_options(drillsim_runner PRIVATE -std=c99 -Wall -Wextra -Werror -fvisibility=hidden -O2
                       -ffp-contract=off)
target_link_libraries(drillsim_runner PRIVATE -static-libgcc -Wl,--no-undefined)
set_target_properties(drillsim_runner PROPERTIES PREFIX "" OUTPUT_NAME "drillsim_runner"
                      LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/runner")

# add_memcheck(NAME): the drivers of `make check-memory` for the FMU NAME of add_fmu:
# memcheck_NAME dlopens the shipped binary (for valgrind); memcheck_NAME_asan links
# the same sources built with AddressSanitizer and UBSan.
function(add_memcheck NAME)
  set(GEN "${CMAKE_BINARY_DIR}/generated/${NAME}")
  set(DRIVER "${ROOT}/tests/memcheck/memcheck_driver.c")
  get_property(MODEL_SOURCES GLOBAL PROPERTY FMU_MODEL_SOURCES_${NAME})
  set(WARNINGS -std=c99 -Wall -Wextra -Werror -Wno-unused-parameter)
  add_executable(memcheck_${NAME} "${DRIVER}" "${GEN}/variables.c")
  add_dependencies(memcheck_${NAME} ${NAME}) # the generated tables come from the FMU's target
  target_include_directories(memcheck_${NAME} PRIVATE "${GEN}" "${FMI_HEADERS}")
  target_compile_options(memcheck_${NAME} PRIVATE ${WARNINGS} -g -O1)
  target_compile_definitions(memcheck_${NAME} PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(memcheck_${NAME} PRIVATE ${CMAKE_DL_LIBS} m)

  set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_executable(memcheck_${NAME}_asan "${DRIVER}" ${FMI_LAYER_SOURCES} ${MODEL_SOURCES} "${GEN}/variables.c")
  add_dependencies(memcheck_${NAME}_asan ${NAME})
  target_include_directories(memcheck_${NAME}_asan PRIVATE "${ROOT}/fmu-src" "${GEN}" "${FMI_HEADERS}"
                             "${SUNDIALS_INCLUDE}")
  target_compile_options(memcheck_${NAME}_asan PRIVATE ${WARNINGS} -g -O1 ${SANITIZE})
  target_compile_definitions(memcheck_${NAME}_asan PRIVATE _POSIX_C_SOURCE=200809L DIRECT_LINK)
  target_link_options(memcheck_${NAME}_asan PRIVATE ${SANITIZE})
  target_link_libraries(memcheck_${NAME}_asan PRIVATE -Wl,--start-group ${SUNDIALS_STATIC} -Wl,--end-group m)
endfunction()

if(MEMCHECK)
  add_memcheck(Drillstring)
endif()

# add_fuzz(NAME): the libFuzzer harness of `make fuzz` (tests/fuzz/fuzz_fmi.c) linked
# with the sources of the FMU NAME under ASan and UBSan.  Needs clang (configure
# with -DCMAKE_C_COMPILER=clang).
function(add_fuzz NAME)
  set(GEN "${CMAKE_BINARY_DIR}/generated/${NAME}")
  get_property(MODEL_SOURCES GLOBAL PROPERTY FMU_MODEL_SOURCES_${NAME})
  set(SANITIZE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_executable(fuzz_${NAME} "${ROOT}/tests/fuzz/fuzz_fmi.c" ${FMI_LAYER_SOURCES} ${MODEL_SOURCES}
                 "${GEN}/variables.c")
  add_dependencies(fuzz_${NAME} ${NAME})
  target_include_directories(fuzz_${NAME} PRIVATE "${ROOT}/fmu-src" "${GEN}" "${FMI_HEADERS}" "${SUNDIALS_INCLUDE}")
  target_compile_options(fuzz_${NAME} PRIVATE -std=c99 -Wall -Wextra -Werror -Wno-unused-parameter -g -O1
                         ${SANITIZE})
  target_compile_definitions(fuzz_${NAME} PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_options(fuzz_${NAME} PRIVATE ${SANITIZE})
  target_link_libraries(fuzz_${NAME} PRIVATE -Wl,--start-group ${SUNDIALS_STATIC} -Wl,--end-group m)
endfunction()

option(FUZZ "also build the libFuzzer harness of `make fuzz` (needs clang)" OFF)
if(FUZZ)
  add_fuzz(Drillstring)
endif()
