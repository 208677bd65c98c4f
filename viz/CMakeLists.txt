add_library(mdem_viz INTERFACE)
