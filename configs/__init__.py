"""The shipped configs, one folder per concept; installed as the package data of cpgctl.configs."""
