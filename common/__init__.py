"""Code shared by every wary service: the contract's messages and keys, the Zenoh session
factory, the service runtime, the robot's constants."""
