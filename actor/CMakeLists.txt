# (component not landed yet)
