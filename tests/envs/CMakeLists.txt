# tests of the module, added with it
