# An asset pipeline on the `lvst` command: every BTF data set (a folder with btf.json, as
# `lvst gen` writes) in LVST_DATASETS_DIR is fitted, synthesized into a larger tileable
# material and packed for an engine. Each step is a custom command that depends on its
# inputs, so the build tool runs only what is out of date and runs data sets in parallel:
#   cmake -S samples/asset_pipeline -B build-assets -G Ninja \
#         -DLVST_EXECUTABLE=/path/to/lvst -DLVST_DATASETS_DIR=/path/to/datasets
#   ninja -C build-assets -j4
# See README.md in this folder.
cmake_minimum_required(VERSION 3.20)
project(lvst_asset_pipeline NONE)

set(LVST_EXECUTABLE "" CACHE FILEPATH "the lvst command (build/bin/lvst or an installed one)")
set(LVST_DATASETS_DIR "" CACHE PATH "folder whose subfolders holding a btf.json are the data sets")
set(LVST_ASSETS_DIR "${CMAKE_BINARY_DIR}/assets" CACHE PATH "where the materials are written")
set(LVST_FIT_ARGS "" CACHE STRING "options for lvst fit, e.g. --layers 4 --brdf lafortune")
set(LVST_TILE_SIZE "256" CACHE STRING "size of the synthesized tileable material, WxH or N")
set(LVST_SYNTH_ARGS "--seed 1" CACHE STRING "further options for lvst synth")
set(LVST_PACK_ARGS "" CACHE STRING "options for lvst pack, e.g. --float32")
set(LVST_THREADS "0" CACHE STRING "worker threads of each lvst run (0: all hardware threads)")
set(LVST_FIT_JOBS "0" CACHE STRING
    "fits run at once (Ninja job pool; 0: as many as the build's -j allows)")
option(LVST_QUIET "run lvst with -q (no progress lines in the build log)" ON)

# Checked here, once, so that a wrong path is one clear line at configure time rather than
# a failing command per data set.
if(NOT LVST_EXECUTABLE)
  message(FATAL_ERROR "LVST_EXECUTABLE is not set: pass -DLVST_EXECUTABLE=/path/to/lvst")
endif()
if(NOT EXISTS "${LVST_EXECUTABLE}" OR IS_DIRECTORY "${LVST_EXECUTABLE}")
  message(FATAL_ERROR "LVST_EXECUTABLE ${LVST_EXECUTABLE}: no such program")
endif()
if(NOT LVST_DATASETS_DIR)
  message(FATAL_ERROR "LVST_DATASETS_DIR is not set: pass -DLVST_DATASETS_DIR=<folder of data sets>")
endif()
if(NOT IS_DIRECTORY "${LVST_DATASETS_DIR}")
  message(FATAL_ERROR "LVST_DATASETS_DIR ${LVST_DATASETS_DIR}: no such folder")
endif()

set(lvst_global --threads ${LVST_THREADS})
if(LVST_QUIET)
  list(APPEND lvst_global -q)
endif()
separate_arguments(fit_args UNIX_COMMAND "${LVST_FIT_ARGS}")
separate_arguments(synth_args UNIX_COMMAND "${LVST_SYNTH_ARGS}")
separate_arguments(pack_args UNIX_COMMAND "${LVST_PACK_ARGS}")
set(fit_pool "")
if(LVST_FIT_JOBS GREATER 0)
  # Fits hold a whole data set in memory: a pool keeps a wide -j from running too many.
  set_property(GLOBAL APPEND PROPERTY JOB_POOLS lvst_fit=${LVST_FIT_JOBS})
  set(fit_pool JOB_POOL lvst_fit)
endif()

# The data sets are found by listing, not named here: the point of the pipeline is that a
# new folder is picked up. CONFIGURE_DEPENDS makes the build re-list them (and each data
# set's files), so adding a data set or an image needs no manual re-configure.
file(GLOB manifests CONFIGURE_DEPENDS "${LVST_DATASETS_DIR}/*/btf.json")
list(SORT manifests)
if(NOT manifests)
  message(FATAL_ERROR "LVST_DATASETS_DIR ${LVST_DATASETS_DIR}: no data set "
                      "(no subfolder holds a btf.json; lvst gen writes them)")
endif()

set(all_packs "")
set(names "")
set(targets "")
foreach(manifest IN LISTS manifests)
  get_filename_component(dataset "${manifest}" DIRECTORY)
  get_filename_component(name "${dataset}" NAME)
  string(MAKE_C_IDENTIFIER "${name}" id)
  if(id IN_LIST names)
    message(FATAL_ERROR "${dataset}: its name gives the target asset_${id}, as another data "
                        "set's does; rename one of them")
  endif()
  list(APPEND names ${id})

  # Every file of the data set: touching or replacing any image refits it.
  file(GLOB_RECURSE dataset_files CONFIGURE_DEPENDS LIST_DIRECTORIES false "${dataset}/*")
  set(out "${LVST_ASSETS_DIR}/${name}")
  set(fitted "${out}/${name}.lvst")
  set(tile "${out}/${name}_tile.lvst")
  set(pack "${out}/${name}.lvstpack")

  # A material is a folder, and the folder is the output the build tracks: lvst writes it
  # under a temporary name and renames it, so its time is that of the finished write. (A file
  # inside it would not do: Ninja creates an output's folder before the command runs, and lvst
  # refuses to write over a folder that is not a material.)
  add_custom_command(
    OUTPUT "${fitted}"
    COMMAND "${LVST_EXECUTABLE}" ${lvst_global} fit "${dataset}" -o "${fitted}" ${fit_args}
    DEPENDS ${dataset_files} "${LVST_EXECUTABLE}"
    COMMENT "lvst fit ${name}"
    ${fit_pool}
    VERBATIM)
  add_custom_command(
    OUTPUT "${tile}"
    COMMAND "${LVST_EXECUTABLE}" ${lvst_global} synth "${fitted}" -o "${tile}"
            --size ${LVST_TILE_SIZE} --tileable ${synth_args}
    DEPENDS "${fitted}" "${LVST_EXECUTABLE}"
    COMMENT "lvst synth ${name}"
    VERBATIM)
  add_custom_command(
    OUTPUT "${pack}"
    COMMAND "${LVST_EXECUTABLE}" ${lvst_global} pack "${tile}" -o "${pack}" ${pack_args}
    DEPENDS "${tile}" "${LVST_EXECUTABLE}"
    COMMENT "lvst pack ${name}"
    VERBATIM)
  # `ninja asset_<name>` builds one data set alone. The commands belong to this target only
  # (`assets` depends on the targets, not on the files), so that no generator can run one
  # command twice at once.
  add_custom_target(asset_${id} DEPENDS "${pack}")
  list(APPEND all_packs "${pack}")
  list(APPEND targets asset_${id})
endforeach()

add_custom_target(assets ALL)
add_dependencies(assets ${targets})
# `cmake --install build-assets --prefix <game>` copies the packed materials, the engine's
# files, into <game>/assets.
install(FILES ${all_packs} DESTINATION assets)
list(LENGTH manifests count)
message(STATUS "lvst asset pipeline: ${count} data set(s) in ${LVST_DATASETS_DIR} -> ${LVST_ASSETS_DIR}")
