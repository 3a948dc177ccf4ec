from cpgctl.cli import main

main()
