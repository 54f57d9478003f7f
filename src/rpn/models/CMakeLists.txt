# owned by the module's author; filled in as the module lands
