"""The SDP layer: acceptance rules, the settings ladder and certificates (:mod:`coop.sdp.lmi`),
and direct assembly of small SDPs for Clarabel (:mod:`coop.sdp.conic`)."""
