"""The trial queue: claims, leases and results (`leases`), waking waiting claims (`wake`) and
the in-process worker of local runs (`local_run`)."""
