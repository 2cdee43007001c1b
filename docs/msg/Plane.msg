# A contact plane of a ProxyCommand: free space is normal·x >= offset.
float64[6] normal
float64 offset
float64 stiffness
