# cmake -DROOT=tree -DSRC=source -P check_tree.cmake: the configure-time
# public-header check (cmake/TesseraLayers.cmake) on one tree.
include("${SRC}/cmake/TesseraLayers.cmake")
tessera_check_public_includes(ROOT "${ROOT}")
