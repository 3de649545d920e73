"""Pieces shared by the algorithms: buffers, callbacks, test environments."""
