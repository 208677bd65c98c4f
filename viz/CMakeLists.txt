find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
