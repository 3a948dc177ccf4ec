from cpgctl.cli.app import main

main()
