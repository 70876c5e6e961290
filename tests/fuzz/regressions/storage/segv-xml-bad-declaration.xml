<?xml on=
