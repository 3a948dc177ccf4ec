from cpgctl.cli import app

app(prog_name="cpgctl")
