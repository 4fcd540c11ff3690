# vehicle tests
