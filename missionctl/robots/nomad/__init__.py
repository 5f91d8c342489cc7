"""The Nomad 200: the Ndirect codec, the serial driver, and a software robot to rehearse on."""
