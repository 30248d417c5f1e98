<model name="x"/>
